// The simulated depth sensor (issue 7, items 2 and 9) against analytic scenes: a wall at a known
// distance (ranges and points in closed form), the field of view and the organized layout from the
// pinhole formulas, far points beyond max range, noise statistics and the generator's stream, the
// optical frame written out by hand, and the replay path: frames written as PCDs and read back by
// io::openSequence integrate into the same map as the clouds themselves.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/io/sequence.hpp"
#include "csqmi/mapping/pcl_adapter.hpp"
#include "csqmi/mapping/scan_integrator.hpp"
#include "csqmi/sim/sensor.hpp"
#include "csqmi/sim/world.hpp"
#include "sim_scenes.hpp"
#include "test_support.hpp"

using namespace csqmi;
using namespace csqmi::sim;
using namespace csqmi::sim::test;
using mapping::VoxelKey;

namespace {
constexpr double kDeg = M_PI / 180.0;

/// The pinhole ray of pixel (u, v) for the default 160 x 120, 58 x 48 deg camera, by hand.
Eigen::Vector3d handRay(int u, int v, int w = 160, int h = 120, double hfov = 58.0,
                        double vfov = 48.0) {
  const double fx = (w / 2.0) / std::tan(hfov / 2 * kDeg),
               fy = (h / 2.0) / std::tan(vfov / 2 * kDeg);
  return Eigen::Vector3d((u - (w - 1) / 2.0) / fx, (v - (h - 1) / 2.0) / fy, 1.0).normalized();
}

/// Closed-form sensed range to the plane x = x0 of a wall of cells [x0, x0 + res) along +x: entry
/// at the plane, exit at the first border of the hit cell after it, a hair inside.
double wallRange(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double x0, double res) {
  const double t_enter = (x0 - p.x()) / d.x();
  double t_exit = (x0 + res - p.x()) / d.x();
  const Eigen::Vector3d q = p + t_enter * d;
  for (int ax = 1; ax < 3; ++ax) {
    if (d[ax] == 0.0) continue;
    const double k = std::floor(q[ax] / res);
    const double border = (d[ax] > 0 ? k + 1 : k) * res;
    t_exit = std::min(t_exit, (border - p[ax]) / d[ax]);
  }
  return t_enter + 0.5 * std::min(res, t_exit - t_enter);
}

SensorConfig noiseless() {
  SensorConfig c;
  c.range_noise_sigma_m = 0.0;
  return c;
}
}  // namespace

TEST_CASE("sensor: the defaults are the issue's", "[sensor]") {
  const SensorConfig c;
  CHECK(c.width_px == 160);
  CHECK(c.height_px == 120);
  CHECK(c.horizontal_fov_deg == 58.0);
  CHECK(c.vertical_fov_deg == 48.0);
  CHECK(c.rate_hz == 5.0);
  CHECK(c.max_range_m == 4.5);
  CHECK(c.range_noise_sigma_m == 0.01);
  const SimulatedDepthSensor s;
  CHECK(s.period_s() == Approx(0.2));
}

TEST_CASE("sensor: ranges and points to a wall at a known distance", "[sensor][wall]") {
  const double res = 0.1;
  const World w = wallWorld(res, 30, 40, 4.0);  // wall cells x in [3.0, 3.1)
  const Eigen::Vector3d p(0.02, 0.013, 0.031);
  const OpticalPose T = levelCamera(p, 0.0);
  const SimulatedDepthSensor s(noiseless());
  const std::vector<double> r = s.trueRanges(w, T);
  std::mt19937_64 rng(1);
  CaptureStats st;
  const pcl::PointCloud<pcl::PointXYZ> cloud = s.capture(w, T, rng, &st);
  CHECK(st.hits == 160u * 120u);
  CHECK(cloud.is_dense);
  const Eigen::Matrix3d R = T.T_W_C().linear();
  int outside = 0;
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) {
      const size_t i = static_cast<size_t>(v) * 160 + u;
      const Eigen::Vector3d d_C = handRay(u, v), d = R * d_C;
      const double expected = wallRange(p, d, 3.0, res);
      REQUIRE(r[i] == Approx(expected).margin(1e-9));
      const pcl::PointXYZ& q = cloud.points[i];
      // The optical point is the unit ray times the range: depth z = range cos(angle).
      CHECK(q.z == Approx(expected * d_C.z()).margin(1e-5));
      CHECK(q.x == Approx(expected * d_C.x()).margin(1e-5));
      // The true hit lies a hair inside the wall cell, so integrating it marks that cell (the
      // float point too, unless the ray clips a cell edge by less than float precision).
      const Eigen::Vector3d W_true = p + d * r[i];
      REQUIRE(w.truthAt(W_true) == Truth::kOccupied);
      const Eigen::Vector3d W_q = p + R * Eigen::Vector3d(q.x, q.y, q.z);
      outside += w.truthAt(W_q) != Truth::kOccupied;
    }
  CHECK(outside <= 2);
  // The centre of the image looks straight at the wall: about 2.98 m plus half a cell.
  CHECK(r[60 * 160 + 80] == Approx(2.98 / std::cos(std::atan(0.5 / s.fx()))).margin(0.06));
}

TEST_CASE("sensor: the field of view and the organized layout follow the pinhole formulas",
          "[sensor][fov]") {
  const SimulatedDepthSensor s(noiseless());
  // fx = (w / 2) / tan(hfov / 2): the outer edges of the image lie exactly at +-29 and +-24 deg.
  CHECK(s.fx() == Approx(80.0 / std::tan(29.0 * kDeg)).epsilon(1e-14));
  CHECK(s.fy() == Approx(60.0 / std::tan(24.0 * kDeg)).epsilon(1e-14));
  CHECK(s.cx() == 79.5);
  CHECK(s.cy() == 59.5);
  CHECK(std::atan((0 - 0.5 - s.cx()) / s.fx()) == Approx(-29.0 * kDeg).epsilon(1e-14));
  CHECK(std::atan((159 + 0.5 - s.cx()) / s.fx()) == Approx(29.0 * kDeg).epsilon(1e-14));
  CHECK(std::atan((119 + 0.5 - s.cy()) / s.fy()) == Approx(24.0 * kDeg).epsilon(1e-14));
  for (int v : {0, 7, 59, 60, 119})
    for (int u : {0, 13, 79, 80, 159}) {
      const Eigen::Vector3d& ray = s.opticalRays()[static_cast<size_t>(v) * 160 + u];
      CHECK((ray - handRay(u, v)).norm() < 1e-15);
    }
  // Against a wall 2 m ahead: pixel (u, v) is at points[v * width + u], with x / z and y / z the
  // pixel's normalized coordinates; the top-left corner lies up and to the left in the world.
  const World w = wallWorld(0.1, 20, 40, 4.0);
  const Eigen::Vector3d p(0.05, 0.05, 0.05);
  const OpticalPose T = levelCamera(p, 0.0);
  std::mt19937_64 rng(2);
  const auto cloud = s.capture(w, T, rng);
  CHECK(cloud.width == 160u);
  CHECK(cloud.height == 120u);
  REQUIRE(cloud.size() == 160u * 120u);
  CHECK(cloud.isOrganized());
  for (int v : {0, 31, 119})
    for (int u : {0, 44, 159}) {
      const pcl::PointXYZ& q = cloud.at(u, v);  // PCL's own organized accessor
      CHECK(&q == &cloud.points[static_cast<size_t>(v) * 160 + u]);
      CHECK(q.x / q.z == Approx((u - 79.5) / s.fx()).epsilon(1e-6));
      CHECK(q.y / q.z == Approx((v - 59.5) / s.fy()).epsilon(1e-6));
    }
  const Eigen::Matrix3d R = T.T_W_C().linear();
  const auto world = [&](const pcl::PointXYZ& q) {
    return Eigen::Vector3d(p + R * Eigen::Vector3d(q.x, q.y, q.z));
  };
  CHECK(world(cloud.at(0, 0)).y() > p.y() + 0.9);  // left: +y for a camera looking along +x
  CHECK(world(cloud.at(0, 0)).z() > p.z() + 0.7);  // up
  CHECK(world(cloud.at(159, 119)).y() < p.y() - 0.9);
  CHECK(world(cloud.at(159, 119)).z() < p.z() - 0.7);
  // The corner's lateral offset over depth: tan of the corner pixel's angle.
  const Eigen::Vector3d c = world(cloud.at(0, 0)) - p;
  CHECK(c.y() / c.x() == Approx(79.5 / s.fx()).epsilon(1e-5));
  CHECK(c.z() / c.x() == Approx(59.5 / s.fy()).epsilon(1e-5));
  // The cloud carries its optical pose (float).
  CHECK((cloud.sensor_origin_.head<3>().cast<double>() - p).norm() < 1e-6);
  CHECK(cloud.sensor_orientation_.angularDistance(Eigen::Quaternionf(R.cast<float>())) < 1e-6);
}

TEST_CASE("sensor: no return within max range gives far points, or NaN", "[sensor][range]") {
  const World w = wallWorld(0.1, 60, 40, 7.0);  // wall at 6 m, beyond 4.5 m
  const OpticalPose T = levelCamera(Eigen::Vector3d(0.05, 0.05, 0.05), 0.3);
  SimulatedDepthSensor s;  // default noise: no effect on rays without a return
  std::mt19937_64 rng(3);
  CaptureStats st;
  const auto cloud = s.capture(w, T, rng, &st);
  CHECK(st.no_return == 160u * 120u);
  CHECK(st.hits == 0u);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d q(cloud.points[i].x, cloud.points[i].y, cloud.points[i].z);
    REQUIRE(q.norm() == Approx(1.5 * 4.5).epsilon(1e-6));
    REQUIRE((q.normalized() - s.opticalRays()[i]).norm() < 1e-6);
  }
  // An integrator with max range 4.5 m clears free space up to max range and marks no hit.
  mapping::OccupancyMap m;
  mapping::IntegratorConfig ic;
  ic.max_range_m = 4.5;
  mapping::ScanIntegrator integ(m, ic);
  const mapping::ScanStats ss = mapping::insertPointCloud(integ, cloud, T.T_W_C());
  CHECK(ss.truncated_max_range == cloud.size());
  CHECK(m.countCells().occupied == 0u);
  CHECK(m.countCells().free > 1000u);

  SensorConfig nan_cfg;
  nan_cfg.no_return_as_far_point = false;
  const SimulatedDepthSensor s2(nan_cfg);
  const auto nan_cloud = s2.capture(w, T, rng);
  CHECK_FALSE(nan_cloud.is_dense);
  for (const auto& q : nan_cloud.points) REQUIRE(std::isnan(q.x));
  // A wall just inside max range returns; one a cell past it does not.
  const World near_max = wallWorld(0.1, 44, 40, 5.0);  // x in [4.4, 4.5)
  const std::vector<double> r =
      SimulatedDepthSensor(noiseless())
          .trueRanges(near_max, levelCamera(Eigen::Vector3d(0.0, 0.05, 0.05), 0.0));
  CHECK(r[60 * 160 + 80] == Approx(4.45).margin(1e-3));
  CHECK(std::isnan(r[0]));  // the corner ray enters the wall cell past 4.5 m
}

TEST_CASE("sensor: range noise has the configured statistics and a fixed stream",
          "[sensor][noise]") {
  const World w = wallWorld(0.1, 20, 40, 4.0);
  const OpticalPose T = levelCamera(Eigen::Vector3d(0.05, 0.05, 0.05), 0.0);
  SensorConfig c;
  c.range_noise_sigma_m = 0.05;
  const SimulatedDepthSensor s(c);
  const std::vector<double> truth = s.trueRanges(w, T);
  std::mt19937_64 rng(42), replay(42);
  const auto cloud = s.capture(w, T, rng);
  // Oracle: the same generator drawn w x h times by a fresh normal distribution, in pixel order.
  std::normal_distribution<double> nd(0.0, 0.05);
  double sum = 0.0, sum2 = 0.0;
  const size_t n = cloud.size();
  for (size_t i = 0; i < n; ++i) {
    const double draw = nd(replay);
    const auto& q = cloud.points[i];
    const double measured = std::sqrt(double(q.x) * q.x + double(q.y) * q.y + double(q.z) * q.z);
    REQUIRE(measured - truth[i] == Approx(draw).margin(2e-6));
    sum += measured - truth[i];
    sum2 += (measured - truth[i]) * (measured - truth[i]);
  }
  CHECK(rng == replay);  // exactly w x h draws
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  CHECK(std::abs(mean) < 4.0 * 0.05 / std::sqrt(double(n)));
  CHECK(sd == Approx(0.05).epsilon(0.03));
  // The sensor's own generator is seeded by config.seed: two sensors, same frames.
  SimulatedDepthSensor a(c), b(c);
  const auto fa = a.capture(w, T), fb = b.capture(w, T);
  for (size_t i = 0; i < n; ++i) REQUIRE(fa.points[i].z == fb.points[i].z);
}

TEST_CASE("sensor: the optical frame of a robot's sensor, by hand", "[sensor][frames]") {
  planning::RobotModel robot = planning::RobotModel::ground(0.5);
  robot.mount = SensorMount{};
  robot.mount.R_t_S = Eigen::Vector3d(0.0, 0.0, 0.5);
  // Level, facing +y: optical z (forward) = +y, optical x (right) = +x, optical y (down) = -z.
  const OpticalPose T = opticalPoseOf(robot, RobotPose(1.0, 2.0, 0.0, M_PI / 2));
  const Eigen::Matrix3d R = T.T_W_C().linear();
  CHECK((R.col(2) - Eigen::Vector3d(0, 1, 0)).norm() < 1e-12);
  CHECK((R.col(0) - Eigen::Vector3d(1, 0, 0)).norm() < 1e-12);
  CHECK((R.col(1) - Eigen::Vector3d(0, 0, -1)).norm() < 1e-12);
  CHECK((T.position() - Eigen::Vector3d(1.0, 2.0, 0.5)).norm() < 1e-12);
  CHECK((R - levelCamera(Eigen::Vector3d(1, 2, 0.5), M_PI / 2).T_W_C().linear()).norm() < 1e-12);
  {
    // Pitched 20 deg nose down (a rotation about the robot's lateral axis): forward
    // (0, cos, -sin), right unchanged (1, 0, 0), down = forward x right = (0, -sin, -cos).
    planning::RobotModel pitched = robot;
    const double th = 20.0 * kDeg;
    pitched.mount.pitch_rad = th;
    const Eigen::Matrix3d P =
        opticalPoseOf(pitched, RobotPose(1.0, 2.0, 0.0, M_PI / 2)).T_W_C().linear();
    CHECK((P.col(2) - Eigen::Vector3d(0, std::cos(th), -std::sin(th))).norm() < 1e-12);
    CHECK((P.col(0) - Eigen::Vector3d(1, 0, 0)).norm() < 1e-12);
    CHECK((P.col(1) - Eigen::Vector3d(0, -std::sin(th), -std::cos(th))).norm() < 1e-12);
  }
  // A wall at y = 4 (cells y in [4.0, 4.1)): every point lies in it.
  std::vector<VoxelKey> cells;
  for (int z = -30; z <= 30; ++z)
    for (int x = -30; x <= 50; ++x) cells.emplace_back(x, 40, z);
  SurfaceWorldOptions o;
  o.margin_m = 3.0;
  const World w = World::fromOccupiedCells(cells, 0.1, o, "wall y");
  std::mt19937_64 rng(4);
  const SimulatedDepthSensor s(noiseless());
  const auto cloud = s.capture(w, T, rng);
  for (const auto& q : cloud.points) {
    const Eigen::Vector3d W_q = T.T_W_C() * Eigen::Vector3d(q.x, q.y, q.z);
    REQUIRE(W_q.y() > 4.0);
    REQUIRE(W_q.y() < 4.1);
  }
}

TEST_CASE("sensor: measured ranges below min range are NaN", "[sensor][range]") {
  const World w = wallWorld(0.1, 2, 40, 3.0);  // wall at x = 0.2
  const OpticalPose T = levelCamera(Eigen::Vector3d(0.05, 0.05, 0.05), 0.0);
  const SimulatedDepthSensor s(noiseless());
  std::mt19937_64 rng(5);
  CaptureStats st;
  const auto cloud = s.capture(w, T, rng, &st);
  CHECK(st.too_near == cloud.size());  // 0.15 m / cos(<= 36 deg) + half a cell < 0.3 m
  for (const auto& q : cloud.points) REQUIRE(std::isnan(q.z));
}

TEST_CASE("sensor: logged frames replay through io::openSequence into the same map",
          "[sensor][replay]") {
  // A closed room 4 x 3 x 2.5 m (0.1 m cells); five noisy frames from different poses.
  const World w =
      World::fromMap(boxRoomMap(0.1, VoxelKey(0, 0, 0), VoxelKey(39, 29, 24)), "room", noFill());
  SimulatedDepthSensor s;  // defaults, noise on
  std::mt19937_64 rng(6);
  const std::string dir = csqmi::test::makeTempDir("csqmi_sim_replay");
  std::vector<pcl::PointCloud<pcl::PointXYZ>> clouds;
  std::vector<OpticalPose> poses;
  const planning::RobotModel robot = planning::RobotModel::ground(0.5);
  for (int k = 0; k < 5; ++k) {
    const RobotPose base(0.7 + 0.6 * k, 1.3 + 0.1 * k, 0.0, -2.0 + 1.1 * k);
    poses.push_back(opticalPoseOf(robot, base));
    clouds.push_back(s.capture(w, poses.back(), rng));
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%02d.pcd", k);
    writeFramePcd(dir + name, clouds.back(), poses.back());
  }
  const auto seq = io::openSequence({dir});
  REQUIRE(seq->size() == 5u);
  mapping::IntegratorConfig ic;
  ic.max_range_m = 4.5;
  mapping::OccupancyMap direct, replayed;
  mapping::ScanIntegrator a(direct, ic), b(replayed, ic);
  for (size_t k = 0; k < 5; ++k) {
    const io::Frame f = seq->frame(k);
    CHECK(f.width == 160u);
    CHECK(f.height == 120u);
    const Pose& T = poses[k].T_W_C();
    CHECK((f.T_W_S.translation() - T.translation()).norm() < 1e-12);
    CHECK((f.T_W_S.linear() - T.linear()).norm() < 1e-12);
    REQUIRE(f.S_points.size() == clouds[k].size());
    for (size_t i = 0; i < f.S_points.size(); ++i) {
      const auto& q = clouds[k].points[i];
      const Eigen::Vector3f& r = f.S_points[i];
      if (std::isnan(q.x)) {
        REQUIRE(std::isnan(r.x()));
      } else {
        REQUIRE(r == Eigen::Vector3f(q.x, q.y, q.z));
      }
    }
    (void)mapping::insertPointCloud(a, clouds[k], T);
    (void)b.integrate(f.S_points, f.T_W_S);
  }
  REQUIRE(direct.numKnown() == replayed.numKnown());
  REQUIRE(direct.numKnown() > 5000u);
  size_t occupied = 0;
  direct.forEachKnown([&](const VoxelKey& k, float v) {
    REQUIRE(replayed.logOdds(k) == v);
    occupied += v > direct.logOddsParams().occupied;
  });
  // Noise (sigma 0.01 m along the ray) pushes a point out of its hit cell when the ray entered
  // that cell within about sigma of the cell's edge; each such point marks a free cell in front
  // of the wall. Measured here: 1.6 % of the 96,000 points (5 frames); without noise none (next
  // test case).
  size_t wrong = 0;
  direct.forEachOccupied([&](const VoxelKey& k, float) { wrong += w.truth(k) == Truth::kFree; });
  CHECK(occupied > 1000u);
  CHECK(wrong < 5u * 160u * 120u / 30u);
  // Writing the cloud's own float viewpoint gives the same frame, pose within float precision.
  writeFramePcd(dir + "/float_pose.pcd", clouds[0]);
  const auto one = io::openSequence({dir + "/float_pose.pcd"});
  CHECK((one->frame(0).T_W_S.translation() - poses[0].T_W_C().translation()).norm() < 1e-5);
  pcl::PointCloud<pcl::PointXYZ> broken = clouds[0];
  broken.width = 7;
  CHECK_THROWS_AS(writeFramePcd(dir + "/broken.pcd", broken, poses[0]), InvalidArgument);
  CHECK_FALSE(std::filesystem::exists(dir + "/broken.pcd"));
}

TEST_CASE("sensor: without noise every hit marks its own truth cell", "[sensor][replay]") {
  const World w = World::fromMap(boxRoomMap(0.08, VoxelKey(-20, -15, 0), VoxelKey(25, 18, 30)),
                                 "room", noFill());
  const SimulatedDepthSensor s(noiseless());
  std::mt19937_64 rng(7);
  mapping::MapConfig mc;
  mc.resolution_m = 0.08;
  mapping::OccupancyMap m(mc);
  mapping::IntegratorConfig ic;
  ic.max_range_m = 4.5;
  mapping::ScanIntegrator integ(m, ic);
  for (int k = 0; k < 8; ++k) {
    const OpticalPose T = levelCamera(Eigen::Vector3d(0.3 - 0.1 * k, 0.2, 1.1), 0.8 * k);
    (void)mapping::insertPointCloud(integ, s.capture(w, T, rng), T.T_W_C());
  }
  // Exact up to rays that clip a cell edge by less than float precision (the point is float).
  size_t occupied = 0, wrong_hits = 0, wrong_free = 0;
  m.forEachOccupied([&](const VoxelKey& k, float) {
    ++occupied;
    wrong_hits += w.truth(k) != Truth::kOccupied;
  });
  m.forEachKnown([&](const VoxelKey& k, float v) {
    if (v < 0) wrong_free += w.truth(k) != Truth::kFree;
  });
  CHECK(occupied > 2000u);
  CHECK(wrong_hits <= 3u);
  CHECK(wrong_free <= 3u);
}

TEST_CASE("sensor: bad configurations name their fields", "[sensor][errors]") {
  SensorConfig c;
  c.width_px = 0;
  c.vertical_fov_deg = 180.0;
  c.min_range_m = 5.0;
  c.far_point_factor = 1.0;
  try {
    c.validate();
    FAIL("no throw");
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    for (const char* f : {"width_px", "vertical_fov_deg", "min_range_m", "far_point_factor"})
      CHECK(what.find(f) != std::string::npos);
  }
  CHECK_THROWS_AS(SimulatedDepthSensor(c), InvalidArgument);
}
