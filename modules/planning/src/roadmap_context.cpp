#include "roadmap_context.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "csqmi/core/error.hpp"
#include "roadmap_common.hpp"

namespace csqmi::planning::roadmap_detail {

RoadmapBody::RoadmapBody(const RobotModel& robot, double yaw_check_step_rad)
    : yaw_check_step_rad_(yaw_check_step_rad) {
  const RobotBody& b = robot.body;
  rotation_invariant_ = b.shape != BodyShape::kBox;
  const double m = b.margin_m;
  r_xy_ = b.shape == BodyShape::kBox ? std::hypot(0.5 * b.length_m + m, 0.5 * b.width_m + m)
                                     : b.radius_m + m;
  if (robot.kind == RobotKind::kGround) {
    z_lo_ = b.clearance_m - m;
    z_hi_ = b.height_m + m;
  } else if (b.shape == BodyShape::kSphere) {
    z_lo_ = -(b.radius_m + m);
    z_hi_ = b.radius_m + m;
  } else {
    z_lo_ = -(0.5 * b.height_m + m);
    z_hi_ = 0.5 * b.height_m + m;
  }
}

Eigen::AlignedBox3d RoadmapBody::sweptBox(const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b) const {
  const Eigen::Vector3d lo(-r_xy_, -r_xy_, z_lo_);
  const Eigen::Vector3d hi(r_xy_, r_xy_, z_hi_);
  return Eigen::AlignedBox3d(a.cwiseMin(b) + lo, a.cwiseMax(b) + hi);
}

std::vector<double> RoadmapBody::halfTurnYaws() const {
  const int n = std::max(2, static_cast<int>(std::ceil(kPi / yaw_check_step_rad_)));
  std::vector<double> yaws;
  std::vector<char> used(n, 0);
  for (int stride = n; stride >= 1; stride /= 2) {
    for (int i = 0; i < n; i += stride) {
      if (!used[i]) {
        used[i] = 1;
        yaws.push_back(kPi * i / n);
      }
    }
    if (stride == 1) break;
  }
  for (int i = 0; i < n; ++i) {
    if (!used[i]) yaws.push_back(kPi * i / n);
  }
  return yaws;
}

bool RoadmapBody::vertexValid(const ValidityOracle& oracle, const Eigen::Vector3d& p) const {
  if (rotation_invariant_) return oracle.isValid(poseAt(p, 0.0));
  for (double yaw : halfTurnYaws()) {
    if (!oracle.isValid(poseAt(p, yaw))) return false;
  }
  return true;
}

bool RoadmapBody::turnValid(const ValidityOracle& oracle, const Eigen::Vector3d& p, double from,
                            double to) const {
  if (rotation_invariant_) return true;
  const double d = angleDiff(from, to);
  const int n = static_cast<int>(std::ceil(std::abs(d) / yaw_check_step_rad_));
  for (int i = 1; i <= n; ++i) {
    if (!oracle.isValid(poseAt(p, from + d * i / n))) return false;
  }
  return true;
}

bool RoadmapBody::edgeValid(const ValidityOracle& oracle, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b) const {
  const double h = headingOf(a.x(), a.y(), b.x(), b.y());
  return oracle.isMotionValid(poseAt(a, h), poseAt(b, h));
}

namespace {

/// The bounds with the ground z (ground) or the altitude bounds (aerial) applied.
Eigen::AlignedBox3d sampleBoxOf(const RobotModel& robot, const RoadmapConfig& cfg) {
  Eigen::AlignedBox3d box = cfg.bounds;
  if (robot.kind == RobotKind::kGround) {
    if (!std::isfinite(cfg.ground_z_m)) {
      throw InvalidArgument(
          "RoadmapConfig.ground_z_m: must be set (finite) for a ground robot: it is the base z "
          "of every vertex (the start's z)");
    }
    box.min().z() = cfg.ground_z_m;
    box.max().z() = cfg.ground_z_m;
    return box;
  }
  box.min().z() = std::max(cfg.bounds.min().z(), robot.min_altitude_m);
  box.max().z() = std::min(cfg.bounds.max().z(), robot.max_altitude_m);
  if (box.min().z() > box.max().z()) {
    throw InvalidArgument(
        "RoadmapConfig.bounds: its z range does not overlap the robot's altitude bounds [" +
        std::to_string(robot.min_altitude_m) + ", " + std::to_string(robot.max_altitude_m) + "]");
  }
  return box;
}

}  // namespace

RoadmapContext::RoadmapContext(const RobotModel& r, RoadmapConfig c) : robot(r), cfg(std::move(c)) {
  robot.validate();
  cfg.validate();
  body = RoadmapBody(robot, cfg.yaw_check_step_rad);
  sample_box = sampleBoxOf(robot, cfg);
}

double RoadmapContext::edgeLength(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return ground() ? planarDistance(a, b) : (b - a).norm();
}

}  // namespace csqmi::planning::roadmap_detail
