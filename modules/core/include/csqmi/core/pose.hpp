#pragma once
/// @file Rigid poses. Naming follows the frame convention T_W_S = sensor-to-world:
/// W_p = T_W_S * S_p.
#include <Eigen/Geometry>

namespace csqmi {

/// A rigid transform; double precision for poses (house style).
using Pose = Eigen::Isometry3d;

/// Builds a pose from a translation and a quaternion (w, x, y, z).
/// The quaternion is normalised; throws InvalidArgument for a non-finite translation, a
/// non-finite quaternion, or one whose norm is (near) zero. `what` names the source in messages.
[[nodiscard]] Pose makePose(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation,
                            const char* what = "pose");

/// Pose from x, y, z and a yaw angle about +z (radians).
[[nodiscard]] Pose makePoseXYZYaw(double x, double y, double z, double yaw_rad);

/// True when every coefficient of the pose is finite.
[[nodiscard]] bool isFinite(const Pose& pose);

}  // namespace csqmi
