#pragma once
/// @file What every part of the roadmap reads and never changes after construction: the robot,
/// the configuration, the sampling box and the validity checks of the body at a vertex, along an
/// edge and while it turns in place. Private to modules/planning/src.
#include <Eigen/Geometry>
#include <vector>

#include "csqmi/planning/roadmap.hpp"
#include "csqmi/planning/robot.hpp"

namespace csqmi::planning::roadmap_detail {

/// The body's validity at the roadmap's elements. A vertex carries no yaw, so it must be valid
/// at every heading its edges may use: one isValid() for a rotation-invariant body (cylinder,
/// sphere), every yaw_check_step_rad over a half turn for a box (the body is symmetric under a
/// half turn).
class RoadmapBody {
 public:
  RoadmapBody() = default;
  /// `robot` must be valid (RobotModel::validate()).
  RoadmapBody(const RobotModel& robot, double yaw_check_step_rad);

  /// True for a cylinder or a sphere: validity does not depend on the yaw.
  [[nodiscard]] bool rotationInvariant() const { return rotation_invariant_; }

  /// The body-inflated AABB of the straight motion from base position a to b (for invalidate()).
  [[nodiscard]] Eigen::AlignedBox3d sweptBox(const Eigen::Vector3d& a,
                                             const Eigen::Vector3d& b) const;

  /// Yaw samples covering a half turn (the body is symmetric under a half turn), coarse first so
  /// an invalid position fails after few checks.
  [[nodiscard]] std::vector<double> halfTurnYaws() const;

  /// A vertex position is valid at every heading its edges may use.
  [[nodiscard]] bool vertexValid(const ValidityOracle& oracle, const Eigen::Vector3d& p) const;

  /// Turning in place at `p` from `from` to `to` is valid (the pose at `from` is assumed checked).
  [[nodiscard]] bool turnValid(const ValidityOracle& oracle, const Eigen::Vector3d& p, double from,
                               double to) const;

  /// An edge: the straight motion at its heading of travel.
  [[nodiscard]] bool edgeValid(const ValidityOracle& oracle, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b) const;

 private:
  bool rotation_invariant_ = true;
  double yaw_check_step_rad_ = 0.1;
  double r_xy_ = 0.0;  // horizontal bounding radius of the body (margin included)
  double z_lo_ = 0.0;  // body's z extent relative to the base
  double z_hi_ = 0.0;
};

/// The robot, the configuration (both validated) and what follows from them.
struct RoadmapContext {
  /// Validates the robot and the config; throws InvalidArgument naming the field (also for a
  /// ground robot without ground_z_m, and for bounds outside the aerial robot's altitudes).
  RoadmapContext(const RobotModel& robot, RoadmapConfig config);

  RobotModel robot;   ///< validated
  RoadmapConfig cfg;  ///< validated
  RoadmapBody body;   ///< the robot's body checks
  /// The sampling box: bounds with ground z (ground) or the altitude bounds (aerial) applied.
  Eigen::AlignedBox3d sample_box;

  /// A ground robot (vertices at ground_z_m, planar edge lengths).
  [[nodiscard]] bool ground() const { return robot.kind == RobotKind::kGround; }
  /// Edge length: planar for a ground robot, 3D for an aerial one.
  [[nodiscard]] double edgeLength(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
};

}  // namespace csqmi::planning::roadmap_detail
