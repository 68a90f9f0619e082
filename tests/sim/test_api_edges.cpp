// Edges of the sim API (issue 10, item 6): zero-size and zero-rate sensors, huge ranges, zero and
// non-unit ray directions, non-finite and far poses, empty pose sets and masks. Every answer is a
// hand-worked value or a csqmi::Error naming the argument (docs/api_edges.md).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/sim/exploration.hpp"
#include "csqmi/sim/observable.hpp"
#include "csqmi/sim/sensor.hpp"
#include "sim_scenes.hpp"

using namespace csqmi;
using namespace csqmi::sim;
using Catch::Matchers::Contains;
using csqmi::sim::test::wallWorld;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TEST_CASE("SensorConfig names zero sizes, rates and ranges, and unrepresentable far points",
          "[sim][edges]") {
  SensorConfig c;
  c.width_px = 0;
  CHECK_THROWS_WITH(SimulatedDepthSensor(c), Contains("width_px"));
  c = SensorConfig{};
  c.rate_hz = 0.0;
  CHECK_THROWS_WITH(c.validate(), Contains("rate_hz"));
  c = SensorConfig{};
  c.max_range_m = 0.0;
  CHECK_THROWS_WITH(c.validate(), Contains("max_range_m"));
  c = SensorConfig{};
  c.horizontal_fov_deg = 180.0;  // a pinhole cannot see 180 deg
  CHECK_THROWS_WITH(c.validate(), Contains("horizontal_fov_deg"));
  c = SensorConfig{};
  c.range_noise_sigma_m = kNaN;
  CHECK_THROWS_WITH(c.validate(), Contains("range_noise_sigma_m"));
  // A far point at 1.5 x 1e300 m is +inf in the cloud's float: the integrator drops it as
  // non-finite instead of clearing space up to max range.
  c = SensorConfig{};
  c.max_range_m = 1e300;
  CHECK_THROWS_WITH(c.validate(), Contains("max_range_m"));
}

TEST_CASE("sensedRange names zero, non-unit and non-finite rays", "[sim][edges]") {
  const World w = wallWorld(0.1, 20, 10, 3.0);  // wall cells x in [2.0, 2.1)
  const Eigen::Vector3d o(0.05, 0.05, 0.05);
  // Hand-worked: the wall is entered at 2.0 - 0.05 m; the sensed point lies half a cell inside.
  CHECK(sensedRange(w, o, Eigen::Vector3d::UnitX(), 4.5) == Approx(1.95 + 0.05));
  CHECK(std::isnan(sensedRange(w, o, Eigen::Vector3d::UnitX(), 1.0)));  // beyond max range
  CHECK_THROWS_WITH(sensedRange(w, o, Eigen::Vector3d::Zero(), 4.5), Contains("dir"));
  CHECK_THROWS_WITH(sensedRange(w, o, Eigen::Vector3d(0.5, 0, 0), 4.5), Contains("unit"));
  CHECK_THROWS_WITH(sensedRange(w, Eigen::Vector3d(kNaN, 0, 0), Eigen::Vector3d::UnitX(), 4.5),
                    Contains("origin"));
  CHECK_THROWS_WITH(sensedRange(w, o, Eigen::Vector3d::UnitX(), kNaN), Contains("max_range_m"));
}

TEST_CASE("captures from non-finite and far poses", "[sim][edges]") {
  const planning::RobotModel robot = planning::RobotModel::ground();
  CHECK_THROWS_WITH(opticalPoseOf(robot, RobotPose(kNaN, 0, 0, 0)), Contains("not finite"));
  CHECK_THROWS_WITH(opticalPoseOf(robot, RobotPose(0, 0, 0, kInf)), Contains("not finite"));
  const World w = wallWorld(0.1, 20, 10, 3.0);
  SensorConfig sc;
  sc.width_px = 4;
  sc.height_px = 3;
  sc.range_noise_sigma_m = 0.0;
  const SimulatedDepthSensor s(sc);
  // Far outside the world every cell is unknown, which is solid: every ray stops at once (range
  // 0, below min range), so every pixel is NaN "too near", none a hit.
  Pose far = Pose::Identity();
  far.translation() = Eigen::Vector3d(1e5, 0, 0);
  CaptureStats st;
  std::mt19937_64 rng(1);
  const auto cloud = s.capture(w, toOptical(SensorPose(far)), rng, &st);
  CHECK(cloud.size() == 12);
  CHECK(st.too_near == 12);
  CHECK(st.hits == 0);
  CHECK(!cloud.is_dense);
  CHECK(std::isnan(cloud.points[0].z));
}

TEST_CASE("empty pose sets and masks", "[sim][edges]") {
  const World w = wallWorld(0.1, 20, 10, 3.0);
  const planning::RobotModel robot = planning::RobotModel::ground();
  SensorConfig sc;
  sc.width_px = 4;
  sc.height_px = 3;
  const ObservableMask m = observableFromPoses(w, robot, sc, {});
  CHECK(m.empty());
  CHECK(m.num_poses == 0);
  CHECK(!m.contains(mapping::VoxelKey(0, 0, 0)));
  CHECK(!m.contains(mapping::VoxelKey(5 * mapping::kKeyLimit, 0, 0)));
  CHECK_THROWS_WITH(m.atResolution(0.0), Contains("resolution_m"));
  CHECK_THROWS_WITH(m.atResolution(kNaN), Contains("resolution_m"));
  CHECK(m.atResolution(0.2).empty());
  CHECK_THROWS_WITH(observableFromPoses(w, robot, sc, {RobotPose(kNaN, 0, 0, 0)}),
                    Contains("not finite"));
  // An empty mask: no cell, no entropy, known fraction 0 by convention (documented).
  const mapping::OccupancyMap map;
  const MetricsRow r = observableMetrics(map, m);
  CHECK(r.entropy_bits == 0.0);
  CHECK(r.known_fraction == 0.0);
  // A mask at another resolution is named.
  ObservableMask one;
  one.resolution_m = 0.2;
  one.cells = {mapping::packKey(mapping::VoxelKey(0, 0, 0))};
  one.occupied = {0};
  CHECK_THROWS_WITH(observableMetrics(map, one), Contains("resolution"));
  // Hand-worked: one unknown observable cell is 1 bit, known fraction 0.
  one.resolution_m = 0.1;
  const MetricsRow u = observableMetrics(map, one);
  CHECK(u.entropy_bits == 1.0);
  CHECK(u.known_fraction == 0.0);
  // OpenMP crashes when asked for 10^5 threads.
  CHECK_THROWS_WITH(observableFromPoses(w, robot, sc, {RobotPose()}, 100000),
                    Contains("num_threads"));
  ObservableConfig oc;
  oc.num_threads = 100000;
  CHECK_THROWS_WITH(oc.validate(), Contains("num_threads"));
  oc = ObservableConfig{};
  oc.yaw_count = 0;
  CHECK_THROWS_WITH(oc.validate(), Contains("yaw_count"));
  oc = ObservableConfig{};
  oc.grid.spacing_m = 0.2;
  oc.grid_spacing_m = 0.3;  // not an integer multiple of the lattice's 0.2 m
  CHECK_THROWS_WITH(oc.validate(), Contains("grid_spacing_m"));
}

TEST_CASE("ExplorationConfig names zero durations and resolutions, Explorer bad starts",
          "[sim][edges]") {
  ExplorationConfig c;
  c.max_time_s = 0.0;
  CHECK_THROWS_WITH(c.validate(), Contains("max_time_s"));
  c = ExplorationConfig{};
  c.metrics_period_s = -1.0;
  CHECK_THROWS_WITH(c.validate(), Contains("metrics_period_s"));
  c = ExplorationConfig{};
  c.check_period_s = kNaN;
  CHECK_THROWS_WITH(c.validate(), Contains("check_period_s"));
  c = ExplorationConfig{};
  c.map_resolution_m = 0.0;
  CHECK_THROWS_WITH(c.validate(), Contains("map_resolution_m"));
  const World w = wallWorld(0.1, 20, 10, 3.0);
  const ObservableMask mask;
  ExplorationConfig ok;
  CHECK_THROWS_WITH(Explorer(w, mask, ok, RobotPose(kNaN, 0, 0, 0)), Contains("not finite"));
  CHECK_THROWS_WITH(Explorer(w, mask, ok, RobotPose(1e6, 0, 0, 0)), Contains("not free"));
  ExplorationConfig bad_res;
  bad_res.map_resolution_m = -0.1;
  CHECK_THROWS_WITH(Explorer(w, mask, bad_res, RobotPose()), Contains("resolution_m"));
}

TEST_CASE("PoseGridConfig names an implausible thread count", "[sim][edges]") {
  // 10^5 OpenMP threads crashed the process (as in the other configs' sweep); 256 is the limit.
  sim::PoseGridConfig pg;
  pg.num_threads = 100000;
  CHECK_THROWS_WITH(pg.validate(), Catch::Contains("num_threads"));
  pg.num_threads = 2;
  CHECK_NOTHROW(pg.validate());
}
