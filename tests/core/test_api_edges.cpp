// Edges of the core API (issue 10, item 6): non-finite and degenerate poses, zero and non-unit
// quaternions, huge angles. Every answer is either a hand-worked value or a csqmi::Error whose
// message names the argument (docs/api_edges.md lists them).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "csqmi/core/atomic_file.hpp"
#include "csqmi/core/error.hpp"
#include "csqmi/core/pose.hpp"
#include "csqmi/core/robot_model.hpp"

using namespace csqmi;
using Catch::Matchers::Contains;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
}  // namespace

TEST_CASE("makePose rejects non-finite input and zero quaternions, normalises others",
          "[core][edges]") {
  CHECK_THROWS_WITH(makePose(Eigen::Vector3d(kNaN, 0, 0), Eigen::Quaterniond::Identity(), "p"),
                    Contains("p: translation is not finite"));
  CHECK_THROWS_WITH(makePose(Eigen::Vector3d::Zero(), Eigen::Quaterniond(kInf, 0, 0, 0), "p"),
                    Contains("quaternion is not finite"));
  CHECK_THROWS_AS(makePose(Eigen::Vector3d::Zero(), Eigen::Quaterniond(0, 0, 0, 0)),
                  InvalidArgument);
  CHECK_THROWS_WITH(makePose(Eigen::Vector3d::Zero(), Eigen::Quaterniond(0, 0, 0, 0)),
                    Contains("zero norm"));
  // A non-unit quaternion is normalised: (0, 0, 0, 2) is a half turn about +z.
  const Pose p = makePose(Eigen::Vector3d(1, 2, 3), Eigen::Quaterniond(0, 0, 0, 2));
  CHECK(p.linear()(0, 0) == Approx(-1.0).margin(1e-15));
  CHECK(p.linear()(1, 1) == Approx(-1.0).margin(1e-15));
  CHECK(p.linear()(2, 2) == Approx(1.0).margin(1e-15));
  CHECK((p.linear().transpose() * p.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-15);
}

TEST_CASE("makePoseXYZYaw names a non-finite yaw or position, wraps huge yaws exactly",
          "[core][edges]") {
  CHECK_THROWS_WITH(makePoseXYZYaw(0, 0, 0, kNaN), Contains("yaw is not finite"));
  CHECK_THROWS_WITH(makePoseXYZYaw(0, kInf, 0, 0), Contains("translation is not finite"));
  const double yaw = 1e6;  // cos / sin of the double 1e6, as libm computes them
  const Pose p = makePoseXYZYaw(0, 0, 0, yaw);
  CHECK(p.linear()(0, 0) == Approx(std::cos(yaw)).margin(1e-12));
  CHECK(p.linear()(1, 0) == Approx(std::sin(yaw)).margin(1e-12));
}

TEST_CASE("SensorPose and OpticalPose reject zero, scaled and reflecting rotations",
          "[core][edges]") {
  Pose zero = Pose::Identity();
  zero.linear().setZero();
  CHECK_THROWS_WITH(SensorPose(zero), Contains("SensorPose: rotation is not a proper rotation"));
  Pose scaled = Pose::Identity();
  scaled.linear() *= 2.0;
  CHECK_THROWS_WITH(OpticalPose(scaled), Contains("OpticalPose: rotation"));
  Pose mirror = Pose::Identity();
  mirror.linear()(2, 2) = -1.0;  // orthonormal, det = -1
  CHECK_THROWS_WITH(SensorPose(mirror), Contains("det = -1"));
  Pose nan = Pose::Identity();
  nan.translation().x() = kNaN;
  CHECK_THROWS_WITH(SensorPose(nan), Contains("SensorPose: pose is not finite"));
  CHECK_THROWS_AS(sensorPoses({Pose::Identity(), zero}), InvalidArgument);
}

TEST_CASE("sensorPoseOf names a bad robot pose or mount field", "[core][edges]") {
  SensorMount mount;
  CHECK_THROWS_WITH(sensorPoseOf(RobotPose(kNaN, 0, 0, 0), mount),
                    Contains("robot pose is not finite"));
  mount.pitch_rad = kNaN;
  CHECK_THROWS_WITH(sensorPoseOf(RobotPose(), mount), Contains("pitch_rad"));
  mount.pitch_rad = kPi / 2;  // straight down: outside the mount's (-90, 90) deg
  CHECK_THROWS_WITH(sensorPoseOf(RobotPose(), mount), Contains("pitch_rad"));
  mount.pitch_rad = 0.0;
  mount.R_t_S = Eigen::Vector3d(0, kInf, 0);
  CHECK_THROWS_WITH(sensorPoseOf(RobotPose(), mount), Contains("R_t_S"));
}

TEST_CASE("robotPoseFromSensorPosition names non-finite input", "[core][edges]") {
  SensorMount mount;
  mount.R_t_S = Eigen::Vector3d(0.1, 0, 0.5);
  CHECK_THROWS_WITH(robotPoseFromSensorPosition(Eigen::Vector3d(kNaN, 0, 0), 0.0, mount),
                    Contains("W_p_S"));
  CHECK_THROWS_WITH(robotPoseFromSensorPosition(Eigen::Vector3d::Zero(), kInf, mount),
                    Contains("yaw_rad"));
  mount.R_t_S.x() = kNaN;
  CHECK_THROWS_WITH(robotPoseFromSensorPosition(Eigen::Vector3d::Zero(), 0.0, mount),
                    Contains("R_t_S"));
  // Hand-worked: yaw 90 deg turns the mount offset (0.1, 0, 0.5) into (0, 0.1, 0.5).
  SensorMount ok;
  ok.R_t_S = Eigen::Vector3d(0.1, 0, 0.5);
  const RobotPose r = robotPoseFromSensorPosition(Eigen::Vector3d(1, 1, 1), kPi / 2, ok);
  CHECK(r.x == Approx(1.0).margin(1e-15));
  CHECK(r.y == Approx(0.9).margin(1e-15));
  CHECK(r.z == Approx(0.5).margin(1e-15));
}

TEST_CASE(
    "wrapAngle maps the borders and huge angles to -pi exclusive .. pi inclusive, NaN stays NaN",
    "[core][edges]") {
  CHECK(wrapAngle(-kPi) == kPi);
  CHECK(wrapAngle(kPi) == kPi);
  CHECK(wrapAngle(3 * kPi) == Approx(kPi).margin(1e-12));
  CHECK(wrapAngle(0.0) == 0.0);
  // fmod is exact: 1e10 rad wraps to the same angle as remainder(1e10, 2 pi).
  const double w = wrapAngle(1e10);
  CHECK(w > -kPi);
  CHECK(w <= kPi);
  CHECK(std::cos(w) == Approx(std::cos(1e10)).margin(1e-5));
  CHECK(std::sin(w) == Approx(std::sin(1e10)).margin(1e-5));
  CHECK(std::isnan(wrapAngle(kNaN)));
  CHECK(std::isnan(wrapAngle(kInf)));
  CHECK(std::isnan(angleDiff(0.0, kNaN)));
  CHECK(angleDiff(kPi - 0.1, -kPi + 0.1) == Approx(0.2).margin(1e-12));
}

TEST_CASE("writeFileAtomically names empty and unreachable paths", "[core][edges]") {
  const auto w = [](std::ostream& o) { o << "x"; };
  CHECK_THROWS_WITH(writeFileAtomically("", w), Contains("output path is empty"));
  CHECK_THROWS_AS(writeFileAtomically("/nonexistent_csqmi_dir/a/b.bin", w), IoError);
  CHECK_THROWS_WITH(writeFileAtomically("/nonexistent_csqmi_dir/a/b.bin", w),
                    Contains("/nonexistent_csqmi_dir/a/b.bin"));
  CHECK(!isAtomicTemporaryName(""));
  CHECK(!isAtomicTemporaryName(".tmp.1.2"));  // no final name
  CHECK(isAtomicTemporaryName("map.csqmi.tmp.123.456"));
}
