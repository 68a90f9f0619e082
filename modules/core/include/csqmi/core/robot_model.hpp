#pragma once
/// @file The robot model and the one frame convention of the toolkit.
///
/// Frames (all right-handed):
///   W  world:   z up.
///   R  robot base: x forward, y left, z up; placed by a RobotPose (x, y, z, yaw about +z).
///   S  sensor:  x forward, y left, z up (the frame of information::SensorModel beams).
///   C  optical: z forward, x right, y down (the frame of PCD clouds and of depth images).
///
/// A sensor pose T_W_S and an optical pose T_W_C are distinct types (SensorPose, OpticalPose),
/// converted only by the named helpers below, so a cloud's optical pose cannot be handed to a
/// function that expects the x-forward sensor frame (it would score a camera looking sideways).
#include <Eigen/Geometry>
#include <vector>

#include "csqmi/core/pose.hpp"

namespace csqmi {

/// Planar pose of a robot base in the world: position (metres, z up) and heading about +z.
struct RobotPose {
  double x = 0.0, y = 0.0, z = 0.0;
  double yaw_rad = 0.0;

  RobotPose() = default;
  RobotPose(double x_, double y_, double z_, double yaw) : x(x_), y(y_), z(z_), yaw_rad(yaw) {}
  [[nodiscard]] Eigen::Vector3d position() const { return {x, y, z}; }
  /// T_W_R: robot-to-world.
  [[nodiscard]] Pose toIsometry() const;
  /// True when every field is finite.
  [[nodiscard]] bool isFinite() const;
};

/// Where the sensor sits on the robot: T_R_S as a translation and a pitch (positive = nose
/// down, a rotation about the robot's +y axis) plus a yaw offset about +z.
struct SensorMount {
  Eigen::Vector3d R_t_S{0.0, 0.0, 0.0};  ///< Sensor origin in the robot frame (metres).
  double pitch_rad = 0.0;                ///< Positive tilts the optical axis down.
  double yaw_offset_rad = 0.0;           ///< Sensor heading relative to the robot's.
  /// T_R_S.
  [[nodiscard]] Pose toIsometry() const;
  /// Throws InvalidArgument naming every non-finite field, or |pitch| >= 90 deg.
  void validate() const;
};

/// T_W_S: sensor (x forward, z up) to world. Only built from a RobotPose and a mount, from an
/// OpticalPose, or explicitly from an isometry that is already in the sensor convention.
class SensorPose {
 public:
  SensorPose() = default;
  /// `T_W_S` must map the x-forward sensor frame to the world. Throws InvalidArgument if it is not
  /// finite or its rotation is not orthonormal (a zero or degenerate rotation).
  explicit SensorPose(const Pose& T_W_S);
  [[nodiscard]] const Pose& T_W_S() const { return T_W_S_; }
  [[nodiscard]] Eigen::Vector3d position() const { return T_W_S_.translation(); }
  /// The optical axis (sensor +x) in the world.
  [[nodiscard]] Eigen::Vector3d forward() const { return T_W_S_.linear().col(0); }

 private:
  Pose T_W_S_ = Pose::Identity();
};

/// T_W_C: optical frame (z forward, x right, y down) to world: the pose stored with a PCD cloud.
class OpticalPose {
 public:
  OpticalPose() = default;
  /// `T_W_C` must map the optical frame to the world. Throws like SensorPose's constructor.
  explicit OpticalPose(const Pose& T_W_C);
  [[nodiscard]] const Pose& T_W_C() const { return T_W_C_; }
  [[nodiscard]] Eigen::Vector3d position() const { return T_W_C_.translation(); }

 private:
  Pose T_W_C_ = Pose::Identity();
};

/// Wraps isometries that are already in the sensor convention (each checked like SensorPose's
/// constructor).
[[nodiscard]] std::vector<SensorPose> sensorPoses(const std::vector<Pose>& T_W_S);

/// R_S_C: the fixed rotation from the optical frame to the sensor frame (C z -> S x,
/// C x -> S -y, C y -> S -z).
[[nodiscard]] Eigen::Matrix3d rotationSensorFromOptical();

/// The named conversions.
[[nodiscard]] OpticalPose toOptical(const SensorPose& T_W_S);
[[nodiscard]] SensorPose toSensor(const OpticalPose& T_W_C);
/// T_W_S = T_W_R * T_R_S. Throws InvalidArgument for a non-finite robot pose or an invalid mount
/// (SensorMount::validate names the field).
[[nodiscard]] SensorPose sensorPoseOf(const RobotPose& robot, const SensorMount& mount);
/// The robot pose whose mounted sensor is at `W_p_S` with robot heading `yaw_rad` (the inverse of
/// sensorPoseOf's position part: the mount's offset is rotated by the yaw and subtracted).
/// Throws InvalidArgument naming W_p_S, yaw_rad or the mount's R_t_S when not finite.
[[nodiscard]] RobotPose robotPoseFromSensorPosition(const Eigen::Vector3d& W_p_S, double yaw_rad,
                                                    const SensorMount& mount);

/// Wraps an angle to (-pi, pi] (exactly: fmod, so huge angles keep their residue). NaN for a
/// NaN or infinite angle, like the libm functions it stands for (no angle is right there).
[[nodiscard]] double wrapAngle(double a);
/// Signed smallest difference b - a, in (-pi, pi]; NaN when either is not finite.
[[nodiscard]] double angleDiff(double a, double b);

}  // namespace csqmi
