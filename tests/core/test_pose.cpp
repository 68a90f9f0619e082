#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "csqmi/core/error.hpp"
#include "csqmi/core/pose.hpp"
#include "csqmi/core/validate.hpp"

using namespace csqmi;

TEST_CASE("makePose normalises the quaternion and maps points sensor-to-world") {
  // Rotation of 90 deg about z, given unnormalised (scaled by 2).
  const double h = std::sqrt(0.5);
  const Pose T = makePose({1, 2, 3}, Eigen::Quaterniond(2 * h, 0, 0, 2 * h));
  const Eigen::Vector3d W_p = T * Eigen::Vector3d(1, 0, 0);
  // Hand-worked: R_z(90) * (1,0,0) = (0,1,0); plus translation.
  CHECK(W_p.x() == Approx(1.0).margin(1e-12));
  CHECK(W_p.y() == Approx(3.0).margin(1e-12));
  CHECK(W_p.z() == Approx(3.0).margin(1e-12));
}

TEST_CASE("makePose rejects zero and non-finite quaternions and translations") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(makePose({0, 0, 0}, Eigen::Quaterniond(0, 0, 0, 0), "frame 3"),
                    Catch::Contains("frame 3") && Catch::Contains("zero norm"));
  CHECK_THROWS_AS(makePose({0, 0, 0}, Eigen::Quaterniond(nan, 0, 0, 1)), InvalidArgument);
  CHECK_THROWS_WITH(makePose({nan, 0, 0}, Eigen::Quaterniond(1, 0, 0, 0)),
                    Catch::Contains("translation is not finite"));
}

TEST_CASE("makePose keeps the rotation of a quaternion with huge components") {
  // |q|^2 overflows to inf for components near 1e300; the normalised quaternion used to come out
  // all zeros (a zero matrix, points all mapped onto the translation).
  const Pose T = makePose({0, 0, 0}, Eigen::Quaterniond(1e300, 0, 0, 1e300));
  // Hand-worked: (1, 0, 0, 1) / sqrt(2) is 90 deg about z: (1, 0, 0) -> (0, 1, 0).
  const Eigen::Vector3d W_p = T * Eigen::Vector3d(1, 0, 0);
  CHECK(W_p.x() == Approx(0.0).margin(1e-12));
  CHECK(W_p.y() == Approx(1.0).margin(1e-12));
  CHECK(W_p.z() == Approx(0.0).margin(1e-12));
  // Tiny components are still a zero quaternion.
  CHECK_THROWS_WITH(makePose({0, 0, 0}, Eigen::Quaterniond(1e-300, 0, 0, 0)),
                    Catch::Contains("zero norm"));
}

TEST_CASE("makePoseXYZYaw matches a hand-worked rotation") {
  const Pose T = makePoseXYZYaw(0, 0, 1, M_PI);
  const Eigen::Vector3d p = T * Eigen::Vector3d(1, 0, 0);
  CHECK(p.x() == Approx(-1.0));
  CHECK(p.y() == Approx(0.0).margin(1e-12));
  CHECK(p.z() == Approx(1.0));
}

TEST_CASE("Validator names every bad field") {
  Validator v("demo config");
  v.requirePositive(-1.0, "resolution_m");
  v.requireOpenInterval(1.5, 0.0, 1.0, "prob_hit");
  v.requirePositive(2.0, "fine_field");
  REQUIRE_FALSE(v.ok());
  CHECK_THROWS_WITH(v.throwIfInvalid(),
                    Catch::Contains("demo config") && Catch::Contains("resolution_m") &&
                        Catch::Contains("prob_hit") && !Catch::Contains("fine_field"));
}

TEST_CASE("ParseError formats file and line") {
  const ParseError e("scan.pcd", 4, "bad FIELDS");
  CHECK(std::string(e.what()) == "scan.pcd:4: bad FIELDS");
  CHECK(e.line() == 4);
}
