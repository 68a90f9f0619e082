#include "csqmi/planning/robot.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"

namespace csqmi::planning {

const char* toString(RobotKind k) { return k == RobotKind::kGround ? "ground" : "aerial"; }

RobotKind robotKindFromString(const std::string& s) {
  if (s == "ground") return RobotKind::kGround;
  if (s == "aerial") return RobotKind::kAerial;
  throw InvalidArgument("unknown robot '" + s + "' (known: ground, aerial)");
}

const char* toString(BodyShape s) {
  switch (s) {
    case BodyShape::kBox:
      return "box";
    case BodyShape::kCylinder:
      return "cylinder";
    case BodyShape::kSphere:
      return "sphere";
  }
  return "?";
}

BodyShape bodyShapeFromString(const std::string& s) {
  if (s == "box") return BodyShape::kBox;
  if (s == "cylinder") return BodyShape::kCylinder;
  if (s == "sphere") return BodyShape::kSphere;
  throw InvalidArgument("unknown body shape '" + s + "' (known: box, cylinder, sphere)");
}

void RobotBody::validate(RobotKind kind) const {
  Validator v("RobotBody");
  if (shape == BodyShape::kBox) {
    v.requirePositive(length_m, "length_m");
    v.requirePositive(width_m, "width_m");
  } else {
    v.requirePositive(radius_m, "radius_m");
  }
  if (kind == RobotKind::kGround) {
    v.check(shape != BodyShape::kSphere, "shape", "a ground robot's body is a box or a cylinder");
    v.requireNonNegative(clearance_m, "clearance_m");
    v.requirePositive(height_m, "height_m");
    v.check(!(height_m <= clearance_m), "height_m", "must exceed clearance_m");
  } else if (shape != BodyShape::kSphere) {
    v.requirePositive(height_m, "height_m");
  }
  v.requireNonNegative(margin_m, "margin_m");
  v.check(!(margin_m > 5.0), "margin_m", "is implausibly large (> 5 m)");
  v.throwIfInvalid();
}

void MotionLimits::validate(RobotKind kind) const {
  Validator v("MotionLimits");
  v.requirePositive(speed_mps, "speed_mps");
  v.requirePositive(yaw_rate_radps, "yaw_rate_radps");
  if (kind == RobotKind::kAerial) v.requirePositive(climb_rate_mps, "climb_rate_mps");
  v.throwIfInvalid();
}

void RobotModel::validate() const {
  body.validate(kind);
  limits.validate(kind);
  mount.validate();
  if (kind == RobotKind::kAerial) {
    Validator v("RobotModel");
    v.requireFinite(min_altitude_m, "min_altitude_m");
    v.requireFinite(max_altitude_m, "max_altitude_m");
    v.check(!(max_altitude_m < min_altitude_m), "max_altitude_m",
            "must not be below min_altitude_m");
    v.throwIfInvalid();
  }
}

RobotModel RobotModel::ground(double sensor_height_m) {
  RobotModel r;
  r.kind = RobotKind::kGround;
  r.body.shape = BodyShape::kCylinder;
  r.mount.R_t_S = Eigen::Vector3d(0.0, 0.0, sensor_height_m);
  // Tilted down 20 deg: with the 48 deg vertical field of view a level camera 0.5 m up first
  // sees the floor 1.1 m away; tilted, from 0.5 m (obstacles at the robot's feet are seen).
  r.mount.pitch_rad = 20.0 * 3.14159265358979323846 / 180.0;
  return r;
}

RobotModel RobotModel::aerial() {
  RobotModel r;
  r.kind = RobotKind::kAerial;
  r.body.shape = BodyShape::kSphere;
  r.body.radius_m = 0.25;
  r.body.height_m = 0.3;
  r.body.clearance_m = 0.0;
  r.mount.R_t_S = Eigen::Vector3d::Zero();
  return r;
}

namespace {
double headingOf(const RobotPose& a, const RobotPose& b) {
  return std::atan2(b.y - a.y, b.x - a.x);
}
double planarDistance(const RobotPose& a, const RobotPose& b) {
  return std::hypot(b.x - a.x, b.y - a.y);
}
double distance3(const RobotPose& a, const RobotPose& b) {
  return (b.position() - a.position()).norm();
}
// Below this planar distance a segment is a pure turn (no heading of travel is defined).
constexpr double kTinyMove = 1e-9;
// Smallest max_dyaw_rad of timedPath: at most ~3142 rows per half turn (below ~1.5e-9 rad the
// row count overflowed int).
constexpr double kMinRowYawStep = 1e-3;

// Cheap test of MotionLimits::validate (called per segment by the planners); validate() runs only
// to name the bad field. Unchecked, a zero speed gave infinite (or, for a zero-length segment,
// NaN) durations without a word.
void requireLimits(const RobotModel& robot) {
  const MotionLimits& L = robot.limits;
  const bool ok = std::isfinite(L.speed_mps) && L.speed_mps > 0.0 &&
                  std::isfinite(L.yaw_rate_radps) && L.yaw_rate_radps > 0.0 &&
                  (robot.kind == RobotKind::kGround ||
                   (std::isfinite(L.climb_rate_mps) && L.climb_rate_mps > 0.0));
  if (!ok) L.validate(robot.kind);
}

void requireFinitePose(const RobotPose& p, const char* where, const char* name, size_t index) {
  if (p.isFinite()) return;
  std::ostringstream os;
  os.precision(10);
  os << where << ": " << name << " " << index << " (" << p.x << ", " << p.y << ", " << p.z
     << ", yaw " << p.yaw_rad << ") is not finite";
  throw InvalidArgument(os.str());
}
}  // namespace

double segmentDuration(const RobotModel& robot, const RobotPose& a, const RobotPose& b,
                       bool turn_to_b_yaw) {
  requireFinitePose(a, "segmentDuration", "pose", 0);
  requireFinitePose(b, "segmentDuration", "pose", 1);
  requireLimits(robot);
  const MotionLimits& L = robot.limits;
  const double d_xy = planarDistance(a, b);
  double yaw = a.yaw_rad;
  double t = 0.0;
  if (robot.kind == RobotKind::kGround) {
    if (d_xy > kTinyMove) {
      const double h = headingOf(a, b);
      t += std::abs(angleDiff(yaw, h)) / L.yaw_rate_radps + d_xy / L.speed_mps;
      yaw = h;
    }
    if (turn_to_b_yaw) t += std::abs(angleDiff(yaw, b.yaw_rad)) / L.yaw_rate_radps;
    return t;
  }
  const double len = distance3(a, b);
  if (d_xy > kTinyMove) {
    const double h = headingOf(a, b);
    t += std::max({len / L.speed_mps, std::abs(b.z - a.z) / L.climb_rate_mps,
                   std::abs(angleDiff(yaw, h)) / L.yaw_rate_radps});
    yaw = h;
  } else {
    t += std::abs(b.z - a.z) / L.climb_rate_mps;
  }
  if (turn_to_b_yaw) t += std::abs(angleDiff(yaw, b.yaw_rad)) / L.yaw_rate_radps;
  return t;
}

std::vector<TimedPose> timedPath(const RobotModel& robot, const Waypoints& wp,
                                 double max_dyaw_rad) {
  if (!(max_dyaw_rad >= kMinRowYawStep)) {
    throw InvalidArgument("timedPath: max_dyaw_rad must be at least 0.001 (got " +
                          std::to_string(max_dyaw_rad) + ")");
  }
  std::vector<TimedPose> out;
  if (wp.empty()) return out;
  for (size_t i = 0; i < wp.size(); ++i) requireFinitePose(wp[i], "timedPath", "waypoint", i);
  requireLimits(robot);
  const MotionLimits& L = robot.limits;
  double t = 0.0;
  RobotPose cur = wp.front();
  out.push_back({0.0, cur});
  auto push = [&](const RobotPose& p, double dt) {
    if (dt <= 0.0) {
      out.back().pose = p;  // no time passes: same row
      return;
    }
    t += dt;
    out.push_back({t, p});
  };
  // Turn in place from cur.yaw to `yaw`, densified so that a straight line between rows is the
  // motion (a linear yaw interpolation between rows at most max_dyaw_rad apart).
  auto turnTo = [&](double yaw) {
    const double d = angleDiff(cur.yaw_rad, yaw);
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(d) / max_dyaw_rad)));
    if (std::abs(d) < 1e-12) return;
    const double y0 = cur.yaw_rad;
    for (int i = 1; i <= n; ++i) {
      RobotPose p = cur;
      p.yaw_rad = wrapAngle(y0 + d * i / n);
      push(p, std::abs(d) / n / L.yaw_rate_radps);
    }
    cur.yaw_rad = wrapAngle(yaw);
  };
  for (size_t i = 1; i < wp.size(); ++i) {
    const RobotPose& b = wp[i];
    const double d_xy = planarDistance(cur, b);
    if (robot.kind == RobotKind::kGround) {
      if (d_xy > kTinyMove) {
        const double h = headingOf(cur, b);
        turnTo(h);
        RobotPose p = b;
        p.yaw_rad = cur.yaw_rad;
        p.z = cur.z;
        push(p, d_xy / L.speed_mps);
        cur = p;
      }
    } else {
      const double len = distance3(cur, b);
      double h = cur.yaw_rad;
      if (d_xy > kTinyMove) h = headingOf(cur, b);
      const double dyaw = angleDiff(cur.yaw_rad, h);
      const double dur = std::max({len / L.speed_mps, std::abs(b.z - cur.z) / L.climb_rate_mps,
                                   std::abs(dyaw) / L.yaw_rate_radps});
      if (dur > 0.0) {
        // Yaw and position change together: split into rows at most max_dyaw_rad apart.
        const int n = std::max(1, static_cast<int>(std::ceil(std::abs(dyaw) / max_dyaw_rad)));
        const RobotPose a = cur;
        for (int k = 1; k <= n; ++k) {
          const double f = static_cast<double>(k) / n;
          RobotPose p;
          p.x = a.x + f * (b.x - a.x);
          p.y = a.y + f * (b.y - a.y);
          p.z = a.z + f * (b.z - a.z);
          p.yaw_rad = wrapAngle(a.yaw_rad + f * dyaw);
          push(p, dur / n);
        }
        cur = out.back().pose;
        cur.x = b.x;
        cur.y = b.y;
        cur.z = b.z;
      }
    }
  }
  turnTo(wp.back().yaw_rad);
  return out;
}

double pathDuration(const RobotModel& robot, const Waypoints& wp) {
  if (wp.size() < 2) {
    return 0.0;
  }
  for (size_t i = 0; i < wp.size(); ++i) requireFinitePose(wp[i], "pathDuration", "waypoint", i);
  double t = 0.0;
  RobotPose cur = wp.front();
  for (size_t i = 1; i < wp.size(); ++i) {
    const bool last = i + 1 == wp.size();
    t += segmentDuration(robot, cur, wp[i], last);
    // After the segment the robot faces the direction of travel (unless it did not move).
    const double d_xy = planarDistance(cur, wp[i]);
    RobotPose next = wp[i];
    next.yaw_rad = d_xy > kTinyMove ? headingOf(cur, wp[i]) : cur.yaw_rad;
    cur = next;
  }
  return t;
}

double pathLength(const Waypoints& wp) {
  for (size_t i = 0; i < wp.size(); ++i) requireFinitePose(wp[i], "pathLength", "waypoint", i);
  double s = 0.0;
  for (size_t i = 1; i < wp.size(); ++i) s += distance3(wp[i - 1], wp[i]);
  return s;
}

}  // namespace csqmi::planning
