#include "collision_shape.hpp"

namespace csqmi::planning::collision_detail {

namespace {

/// x-interval of the points (x, py, pz) within `rr` of the point (ex, ey, ez).
bool sphereRowSpan(double ex, double ey, double ez, double rr, double py, double pz, double* x0,
                   double* x1) {
  const double q = rr * rr - (py - ey) * (py - ey) - (pz - ez) * (pz - ez);
  if (q < 0.0) return false;
  const double w = std::sqrt(q);
  *x0 = ex - w;
  *x1 = ex + w;
  return true;
}

}  // namespace

Shape placeBody(const RobotModel& robot, const RobotPose& pose, double extra_h, double extra_v) {
  const RobotBody& b = robot.body;
  if (b.shape == BodyShape::kSphere) extra_h = std::hypot(extra_h, extra_v);
  const double m = b.margin_m + extra_h;
  const double mv = b.margin_m + extra_v;
  Shape s;
  s.kind = b.shape == BodyShape::kBox
               ? Kind::kBox
               : (b.shape == BodyShape::kCylinder ? Kind::kCylinder : Kind::kSphere);
  s.cx = pose.x;
  s.cy = pose.y;
  s.cos_yaw = std::cos(pose.yaw_rad);
  s.sin_yaw = std::sin(pose.yaw_rad);
  s.r = b.radius_m + m;
  s.hx = 0.5 * b.length_m + m;
  s.hy = 0.5 * b.width_m + m;
  if (robot.kind == RobotKind::kGround) {
    // The base sits on the floor: the body spans clearance .. height above it (robot.hpp).
    const double z_lo = pose.z + b.clearance_m - mv;
    const double z_hi = pose.z + b.height_m + mv;
    s.cz = 0.5 * (z_lo + z_hi);
    s.hz = 0.5 * (z_hi - z_lo);
  } else {
    s.cz = pose.z;
    s.hz = s.kind == Kind::kSphere ? s.r : 0.5 * b.height_m + mv;
  }
  return s;
}

Shape capsule(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r) {
  Shape s;
  s.kind = Kind::kCapsule;
  const Eigen::Vector3d c = 0.5 * (p0 + p1), a = 0.5 * (p1 - p0);
  s.cx = c.x();
  s.cy = c.y();
  s.cz = c.z();
  s.ax = a.x();
  s.ay = a.y();
  s.az = a.z();
  s.r = r;
  s.hz = std::abs(a.z()) + r;
  return s;
}

double rotationRadius(const RobotModel& robot) {
  if (robot.body.shape != BodyShape::kBox) return 0.0;
  const Shape s = placeBody(robot, RobotPose());
  return std::hypot(s.hx, s.hy);
}

bool capsuleRowSpan(const Shape& s, double rr, double py, double pz, double* x0, double* x1) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  auto take = [&](double a, double b) {
    lo = std::min(lo, a);
    hi = std::max(hi, b);
  };
  double a, b;
  const Eigen::Vector3d p0(s.cx - s.ax, s.cy - s.ay, s.cz - s.az);
  if (sphereRowSpan(p0.x(), p0.y(), p0.z(), rr, py, pz, &a, &b)) take(a, b);
  if (sphereRowSpan(s.cx + s.ax, s.cy + s.ay, s.cz + s.az, rr, py, pz, &a, &b)) take(a, b);
  const Eigen::Vector3d d(2 * s.ax, 2 * s.ay, 2 * s.az);
  const double len = d.norm();
  if (len > 1e-12) {
    // w = P(x) - p0 = (t, by, bz), t = x - p0.x; along the axis: s(t) = t ux + k.
    const Eigen::Vector3d u = d / len;
    const double by = py - p0.y(), bz = pz - p0.z();
    const double k = by * u.y() + bz * u.z();
    // Perpendicular distance^2 = t^2 (1 - ux^2) - 2 t ux k + by^2 + bz^2 - k^2 <= rr^2.
    const double A = 1.0 - u.x() * u.x(), B = -2.0 * u.x() * k;
    const double C = by * by + bz * bz - k * k - rr * rr;
    double c0 = -std::numeric_limits<double>::infinity(), c1 = -c0;
    bool ok = true;
    if (A < 1e-12) {
      ok = C <= 0.0;  // axis along x: the same distance along the whole row
    } else {
      const double disc = B * B - 4.0 * A * C;
      ok = disc >= 0.0;
      if (ok) {
        const double sq = std::sqrt(disc);
        c0 = (-B - sq) / (2.0 * A);
        c1 = (-B + sq) / (2.0 * A);
      }
    }
    double s0, s1;  // 0 <= t ux + k <= len
    if (ok && slab(u.x(), k - 0.5 * len, 0.5 * len, &s0, &s1)) {
      const double t0 = std::max(c0, s0), t1 = std::min(c1, s1);
      if (t0 <= t1) take(p0.x() + t0, p0.x() + t1);
    }
  }
  *x0 = lo;
  *x1 = hi;
  return lo <= hi;
}

}  // namespace csqmi::planning::collision_detail
