#pragma once
/// @file Robot models for planning: body, sensor mount, motion limits and the motion model.
///
/// Motion model (documented in docs/planning.md):
///  - Ground robot (differential drive, planar at a fixed base height): between two waypoints it
///    turns in place to face the next one, drives straight, and at the end of a path turns in place
///    to the goal heading. Duration D = sum length / v + sum |dyaw| / yaw_rate (issue 6 item 7).
///  - Aerial robot (R3 x SO2): flies straight segments, yawing to face the direction of travel
///    while it flies; a segment takes max(length / v, |dz| / climb_rate, |dyaw| / yaw_rate), and at
///    the end of a path it turns to the goal heading (same formula with length 0).
/// Headings along a path therefore follow the direction of travel for both robots (the sensor
/// sees where the robot goes), except at the start and the goal.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "csqmi/core/robot_model.hpp"

namespace csqmi::planning {

enum class RobotKind { kGround, kAerial };
[[nodiscard]] const char* toString(RobotKind k);
/// "ground" or "aerial"; throws InvalidArgument naming the text otherwise.
[[nodiscard]] RobotKind robotKindFromString(const std::string& s);

enum class BodyShape { kBox, kCylinder, kSphere };
[[nodiscard]] const char* toString(BodyShape s);
/// "box", "cylinder" or "sphere"; throws InvalidArgument otherwise.
[[nodiscard]] BodyShape bodyShapeFromString(const std::string& s);

/// The robot's collision body in its base frame R (x forward, y left, z up).
///  - Ground robot: a box (length x width) or a vertical cylinder (radius) footprint centred on
///    the base's x, y, spanning z from base.z + clearance_m to base.z + height_m (the base sits on
///    the floor; cells below the clearance are the floor and never collide).
///  - Aerial robot: a sphere (radius), a vertical cylinder (radius, height_m) or a box
///    (length x width x height_m) centred on the base position.
/// Every dimension is inflated by margin_m on every side.
struct RobotBody {
  BodyShape shape = BodyShape::kCylinder;
  double length_m = 0.5;      ///< Box: extent along R x.
  double width_m = 0.4;       ///< Box: extent along R y.
  double radius_m = 0.22;     ///< Cylinder, sphere.
  double height_m = 0.45;     ///< Ground: top above the floor; aerial box/cylinder: full height.
  double clearance_m = 0.15;  ///< Ground: bottom of the body above the floor.
  double margin_m = 0.05;     ///< Safety margin added on every side.
  /// Throws InvalidArgument naming every bad field (kind decides which fields matter).
  void validate(RobotKind kind) const;
};

/// Speed limits of the motion model.
struct MotionLimits {
  double speed_mps = 0.5;         ///< Linear speed (Charrow et al. 2015, Sect. VI-C: 0.5 m/s).
  double yaw_rate_radps = 0.785;  ///< Turn rate (45 deg/s).
  double climb_rate_mps = 0.3;    ///< Aerial: vertical speed.
  void validate(RobotKind kind) const;
};

/// A robot: kind, body, where the sensor sits, limits, and (aerial) the base altitude bounds.
struct RobotModel {
  RobotKind kind = RobotKind::kGround;
  RobotBody body;
  SensorMount mount;
  MotionLimits limits;
  double min_altitude_m = 0.5;  ///< Aerial: bounds of the base's z (world).
  double max_altitude_m = 2.5;
  void validate() const;

  /// Defaults for a ground robot with the sensor `sensor_height_m` above the floor: cylinder body
  /// r = 0.22 m (+0.05 m margin), 0.15 - 0.45 m above the floor (with the margin: 0.1 - 0.5 m, up
  /// to the sensor: a camera on top), the sensor pitched 20 deg down,
  /// 0.5 m/s, 45 deg/s.
  [[nodiscard]] static RobotModel ground(double sensor_height_m = 0.5);
  /// Defaults for an aerial robot: sphere r = 0.25 m (+0.05 m margin), sensor at the centre,
  /// 0.5 m/s, climb 0.3 m/s, 45 deg/s, base altitude 0.5 - 2.5 m.
  [[nodiscard]] static RobotModel aerial();

  /// Sensor pose of a base pose.
  [[nodiscard]] SensorPose sensorPose(const RobotPose& base) const {
    return sensorPoseOf(base, mount);
  }
  /// Base pose whose sensor sits at `W_p_S` with heading `yaw_rad`.
  [[nodiscard]] RobotPose baseFromSensor(const Eigen::Vector3d& W_p_S, double yaw_rad) const {
    return robotPoseFromSensorPosition(W_p_S, yaw_rad, mount);
  }
};

/// Duration of moving from `a` to `b` under the motion model (seconds): ground turn-drive(-turn
/// when `turn_to_b_yaw`), aerial max(...) as in the file comment. When `turn_to_b_yaw` is false,
/// the motion ends facing the direction of travel (b's yaw is ignored). Throws InvalidArgument for
/// a non-finite pose or invalid robot.limits (MotionLimits::validate names the field).
[[nodiscard]] double segmentDuration(const RobotModel& robot, const RobotPose& a,
                                     const RobotPose& b, bool turn_to_b_yaw);

/// A path of waypoints (base poses). Only the first waypoint's yaw (the start heading) and the
/// last one's (the goal heading) are used; in between the heading follows the direction of travel.
using Waypoints = std::vector<RobotPose>;

/// One sample of a timed path.
struct TimedPose {
  double t_s = 0.0;
  RobotPose pose;
};

/// Expands waypoints into the motion the model executes: for each segment a turn in place (ground)
/// or a combined move (aerial), the last waypoint's yaw reached at the end. Rows are the corners of
/// the motion (turns are densified every `max_dyaw_rad` so straight interpolation between rows is
/// the motion); times strictly increase; the last t_s is the total duration. Empty for no
/// waypoints. Throws InvalidArgument when max_dyaw_rad is below 0.001 rad (or NaN), a waypoint is
/// not finite, or robot.limits is invalid.
[[nodiscard]] std::vector<TimedPose> timedPath(const RobotModel& robot, const Waypoints& waypoints,
                                               double max_dyaw_rad = 0.2);

/// Total duration of a waypoint path (the last row of timedPath); 0 for fewer than 2 waypoints.
/// Throws InvalidArgument as timedPath for a non-finite waypoint or invalid limits.
[[nodiscard]] double pathDuration(const RobotModel& robot, const Waypoints& waypoints);
/// Length of the path's position polyline (metres); 0 for fewer than 2 waypoints. Throws
/// InvalidArgument naming a non-finite waypoint.
[[nodiscard]] double pathLength(const Waypoints& waypoints);

/// Validity queries a planner needs; implemented by CollisionChecker, and by analytic worlds in
/// tests. Every const member must be safe to call from many threads at once.
class ValidityOracle {
 public:
  virtual ~ValidityOracle() = default;
  /// The body at `pose` is collision-free.
  [[nodiscard]] virtual bool isValid(const RobotPose& pose) const = 0;
  /// The motion from `a` to `b` under the motion model (ground: turn in place at a to face b,
  /// drive straight, keep that heading; aerial: straight line with yaw interpolated) is
  /// collision-free, checked at least every half voxel of travel and every few degrees of turn.
  [[nodiscard]] virtual bool isMotionValid(const RobotPose& a, const RobotPose& b) const = 0;
};

}  // namespace csqmi::planning
