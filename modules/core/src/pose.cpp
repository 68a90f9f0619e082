#include "csqmi/core/pose.hpp"

#include <cmath>
#include <sstream>

#include "csqmi/core/error.hpp"

namespace csqmi {

Pose makePose(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation,
              const char* what) {
  if (!translation.allFinite()) {
    std::ostringstream os;
    os << what << ": translation is not finite (" << translation.transpose() << ")";
    throw InvalidArgument(os.str());
  }
  if (!rotation.coeffs().allFinite()) {
    std::ostringstream os;
    os << what << ": quaternion is not finite (w=" << rotation.w() << " x=" << rotation.x()
       << " y=" << rotation.y() << " z=" << rotation.z() << ")";
    throw InvalidArgument(os.str());
  }
  // Scaled by the largest component first: the norm of a quaternion with components near 1e300
  // overflows to inf, and normalizing by it gave an all-zero "rotation" (found by fuzzing the
  // PCD, TUM and .graph readers).
  const double largest = rotation.coeffs().cwiseAbs().maxCoeff();
  const Eigen::Quaterniond scaled(rotation.coeffs() / (largest > 0.0 ? largest : 1.0));
  const double n = largest * scaled.norm();
  if (!(n > 1e-9)) {
    std::ostringstream os;
    os << what << ": quaternion has zero norm (w=" << rotation.w() << " x=" << rotation.x()
       << " y=" << rotation.y() << " z=" << rotation.z() << ")";
    throw InvalidArgument(os.str());
  }
  Pose p = Pose::Identity();
  p.linear() = scaled.normalized().toRotationMatrix();
  p.translation() = translation;
  return p;
}

Pose makePoseXYZYaw(double x, double y, double z, double yaw_rad) {
  if (!std::isfinite(yaw_rad)) throw InvalidArgument("pose: yaw is not finite");
  return makePose(Eigen::Vector3d(x, y, z),
                  Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ())),
                  "pose (x y z yaw)");
}

bool isFinite(const Pose& pose) { return pose.matrix().allFinite(); }

}  // namespace csqmi
