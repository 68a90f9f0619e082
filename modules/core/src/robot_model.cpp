#include "csqmi/core/robot_model.hpp"

#include <cmath>
#include <sstream>

#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"
#include "csqmi/internal/constants.hpp"

namespace csqmi {

namespace {
using internal::kPi;

void requireRigid(const Pose& T, const char* what) {
  if (!T.matrix().allFinite()) {
    throw InvalidArgument(std::string(what) + ": pose is not finite");
  }
  const Eigen::Matrix3d R = T.linear();
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(err < 1e-6) || !(R.determinant() > 0.0)) {
    std::ostringstream os;
    os << what << ": rotation is not a proper rotation (|R^T R - I| = " << err
       << ", det = " << R.determinant() << "; a zero or degenerate rotation?)";
    throw InvalidArgument(os.str());
  }
}
}  // namespace

Pose RobotPose::toIsometry() const {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = position();
  return T;
}

bool RobotPose::isFinite() const {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::isfinite(yaw_rad);
}

Pose SensorMount::toIsometry() const {
  Pose T = Pose::Identity();
  // Yaw about +z, then pitch about the yawed +y (positive = optical axis down).
  T.linear() = (Eigen::AngleAxisd(yaw_offset_rad, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  T.translation() = R_t_S;
  return T;
}

void SensorMount::validate() const {
  Validator v("SensorMount");
  v.check(R_t_S.allFinite(), "R_t_S", "must be finite");
  v.requireFinite(pitch_rad, "pitch_rad");
  v.requireFinite(yaw_offset_rad, "yaw_offset_rad");
  v.check(!(std::abs(pitch_rad) >= kPi / 2), "pitch_rad", "must lie in (-pi/2, pi/2)");
  v.throwIfInvalid();
}

SensorPose::SensorPose(const Pose& T_W_S) : T_W_S_(T_W_S) { requireRigid(T_W_S, "SensorPose"); }

OpticalPose::OpticalPose(const Pose& T_W_C) : T_W_C_(T_W_C) { requireRigid(T_W_C, "OpticalPose"); }

std::vector<SensorPose> sensorPoses(const std::vector<Pose>& T_W_S) {
  std::vector<SensorPose> out;
  out.reserve(T_W_S.size());
  for (const Pose& T : T_W_S) out.emplace_back(T);
  return out;
}

Eigen::Matrix3d rotationSensorFromOptical() {
  Eigen::Matrix3d R;
  // Columns: the optical axes x (right), y (down), z (forward) written in the sensor frame.
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(1, 0, 0);
  return R;
}

OpticalPose toOptical(const SensorPose& T_W_S) {
  Pose T = T_W_S.T_W_S();
  T.linear() = T.linear() * rotationSensorFromOptical();
  return OpticalPose(T);
}

SensorPose toSensor(const OpticalPose& T_W_C) {
  Pose T = T_W_C.T_W_C();
  T.linear() = T.linear() * rotationSensorFromOptical().transpose();
  return SensorPose(T);
}

namespace {
/// Cheap test of what SensorMount::validate checks (called per pose by planners); the full
/// validate() only runs to name the bad fields.
bool mountOk(const SensorMount& m) {
  return m.R_t_S.allFinite() && std::isfinite(m.yaw_offset_rad) && std::abs(m.pitch_rad) < kPi / 2;
}
}  // namespace

SensorPose sensorPoseOf(const RobotPose& robot, const SensorMount& mount) {
  if (!robot.isFinite()) throw InvalidArgument("sensorPoseOf: robot pose is not finite");
  // An unchecked mount gave "SensorPose: pose is not finite" for a NaN pitch (not naming the
  // field) and accepted a pitch of 90 deg that SensorMount::validate rejects.
  if (!mountOk(mount)) mount.validate();
  return SensorPose(robot.toIsometry() * mount.toIsometry());
}

RobotPose robotPoseFromSensorPosition(const Eigen::Vector3d& W_p_S, double yaw_rad,
                                      const SensorMount& mount) {
  // Non-finite input used to come back as a NaN robot pose without a word.
  if (!W_p_S.allFinite()) {
    throw InvalidArgument("robotPoseFromSensorPosition: W_p_S is not finite");
  }
  if (!std::isfinite(yaw_rad)) {
    throw InvalidArgument("robotPoseFromSensorPosition: yaw_rad is not finite");
  }
  if (!mount.R_t_S.allFinite()) {
    throw InvalidArgument("robotPoseFromSensorPosition: mount R_t_S is not finite");
  }
  const Eigen::Vector3d off =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * mount.R_t_S;
  const Eigen::Vector3d p = W_p_S - off;
  return RobotPose(p.x(), p.y(), p.z(), yaw_rad);
}

double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

double angleDiff(double a, double b) { return wrapAngle(b - a); }

}  // namespace csqmi
