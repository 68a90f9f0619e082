// The one frame convention: robot base -> mount -> sensor (x forward) -> optical (z forward),
// checked against a hand-computed camera, and the type wall between sensor and optical poses.
#include <catch2/catch.hpp>
#include <cmath>
#include <type_traits>

#include "csqmi/core/error.hpp"
#include "csqmi/core/robot_model.hpp"

using namespace csqmi;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

// A sensor pose must never be built implicitly from an optical pose or a raw isometry.
static_assert(!std::is_convertible_v<OpticalPose, SensorPose>);
static_assert(!std::is_convertible_v<SensorPose, OpticalPose>);
static_assert(!std::is_convertible_v<Pose, SensorPose>);
static_assert(!std::is_convertible_v<Pose, OpticalPose>);

TEST_CASE("a camera on a robot, by hand: base yawed 90 deg, mount 0.2 m forward, 0.5 m up") {
  // Robot at (1, 2, 0) facing +y (yaw 90 deg). Sensor 0.2 m ahead of the base and 0.5 m up,
  // looking forward: in the world it sits at (1, 2.2, 0.5) and looks along +y.
  SensorMount mount;
  mount.R_t_S = Eigen::Vector3d(0.2, 0.0, 0.5);
  const RobotPose base(1.0, 2.0, 0.0, kPi / 2);
  const SensorPose S = sensorPoseOf(base, mount);
  CHECK(S.position().isApprox(Eigen::Vector3d(1.0, 2.2, 0.5), 1e-12));
  CHECK(S.forward().isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  // Sensor frame: y left = world -x, z up = world +z.
  CHECK((S.T_W_S().linear().col(1)).isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));
  CHECK((S.T_W_S().linear().col(2)).isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
  // Optical frame of the same camera: z forward = world +y, x right = world +x, y down = -z.
  const OpticalPose C = toOptical(S);
  CHECK(C.position().isApprox(S.position(), 1e-12));
  CHECK(C.T_W_C().linear().col(2).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  CHECK(C.T_W_C().linear().col(0).isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  CHECK(C.T_W_C().linear().col(1).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
  // A point 3 m in front of the camera, 0.1 m right, 0.2 m below the axis (optical coordinates
  // (0.1, 0.2, 3)) is at world (1.1, 5.2, 0.3).
  const Eigen::Vector3d W_p = C.T_W_C() * Eigen::Vector3d(0.1, 0.2, 3.0);
  CHECK(W_p.isApprox(Eigen::Vector3d(1.1, 5.2, 0.3), 1e-12));
  // And back.
  CHECK(toSensor(C).T_W_S().isApprox(S.T_W_S(), 1e-12));
  // The inverse of the position part.
  const RobotPose back = robotPoseFromSensorPosition(S.position(), base.yaw_rad, mount);
  CHECK(back.x == Approx(1.0));
  CHECK(back.y == Approx(2.0));
  CHECK(std::abs(back.z) < 1e-12);
}

TEST_CASE("a mount pitched down 30 deg looks down 30 deg") {
  SensorMount mount;
  mount.pitch_rad = 30.0 * kPi / 180.0;
  const SensorPose S = sensorPoseOf(RobotPose(0, 0, 0, 0), mount);
  CHECK(S.forward().isApprox(Eigen::Vector3d(std::cos(kPi / 6), 0, -std::sin(kPi / 6)), 1e-12));
  mount.pitch_rad = kPi / 2;
  CHECK_THROWS_AS(mount.validate(), InvalidArgument);
}

TEST_CASE("degenerate rotations and non-finite poses are rejected with a message") {
  Pose zero = Pose::Identity();
  zero.linear().setZero();
  CHECK_THROWS_WITH(SensorPose(zero), Catch::Contains("not a proper rotation"));
  CHECK_THROWS_AS(OpticalPose(zero), InvalidArgument);
  Pose mirror = Pose::Identity();
  mirror.linear()(0, 0) = -1.0;  // a reflection is orthonormal but not a rotation
  CHECK_THROWS_AS(SensorPose(mirror), InvalidArgument);
  Pose nan = Pose::Identity();
  nan.translation().x() = std::nan("");
  CHECK_THROWS_WITH(SensorPose(nan), Catch::Contains("not finite"));
  CHECK_THROWS_AS(sensorPoseOf(RobotPose(0, std::nan(""), 0, 0), SensorMount{}), InvalidArgument);
}

TEST_CASE("angle helpers wrap into the half-open interval from -pi to pi") {
  CHECK(wrapAngle(3 * kPi) == Approx(kPi));
  CHECK(wrapAngle(-kPi) == Approx(kPi));
  CHECK(wrapAngle(0.5) == Approx(0.5));
  CHECK(angleDiff(kPi - 0.1, -kPi + 0.1) == Approx(0.2));
  CHECK(angleDiff(0.2, -0.3) == Approx(-0.5));
}
