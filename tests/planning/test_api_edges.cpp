// Edges of the planning API (issue 10, item 6): non-finite and far poses, empty and zero-length
// paths, zero, negative and tiny speeds, spacings and steps, empty goal sets. Every answer is a
// hand-worked value or a csqmi::Error naming the argument (docs/api_edges.md).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/planning/collision.hpp"
#include "csqmi/planning/frontiers.hpp"
#include "csqmi/planning/planner.hpp"
#include "csqmi/planning/roadmap.hpp"
#include "csqmi/planning/robot.hpp"
#include "csqmi/planning/view_poses.hpp"

using namespace csqmi;
using namespace csqmi::planning;
using Catch::Matchers::Contains;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

/// Every pose and motion valid: isolates the roadmap's own argument handling.
class OpenSpace final : public ValidityOracle {
 public:
  [[nodiscard]] bool isValid(const RobotPose& p) const override { return p.isFinite(); }
  [[nodiscard]] bool isMotionValid(const RobotPose& a, const RobotPose& b) const override {
    return a.isFinite() && b.isFinite();
  }
};
}  // namespace

TEST_CASE("segmentDuration and pathDuration name non-finite poses and bad limits",
          "[planning][edges]") {
  const RobotModel g = RobotModel::ground();
  // Hand-worked: 2 m straight ahead at 0.5 m/s, no turn: 4 s; then a quarter turn at 0.785
  // rad/s.
  CHECK(segmentDuration(g, RobotPose(0, 0, 0, 0), RobotPose(2, 0, 0, kPi / 2), false) ==
        Approx(4.0));
  CHECK(segmentDuration(g, RobotPose(0, 0, 0, 0), RobotPose(2, 0, 0, kPi / 2), true) ==
        Approx(4.0 + (kPi / 2) / 0.785));
  // A zero-length segment without a turn takes no time.
  CHECK(segmentDuration(g, RobotPose(1, 1, 0, 0.3), RobotPose(1, 1, 0, 0.3), true) == 0.0);
  CHECK_THROWS_WITH(segmentDuration(g, RobotPose(kNaN, 0, 0, 0), RobotPose(), true),
                    Contains("segmentDuration") && Contains("not finite"));
  CHECK_THROWS_WITH(segmentDuration(g, RobotPose(), RobotPose(0, 0, 0, kInf), true),
                    Contains("not finite"));
  RobotModel stuck = g;
  stuck.limits.speed_mps = 0.0;  // the duration used to be +inf (0 for a zero-length segment)
  CHECK_THROWS_WITH(segmentDuration(stuck, RobotPose(), RobotPose(1, 0, 0, 0), false),
                    Contains("speed_mps"));
  stuck = RobotModel::aerial();
  stuck.limits.climb_rate_mps = -1.0;
  CHECK_THROWS_WITH(pathDuration(stuck, {RobotPose(), RobotPose(0, 0, 1, 0)}),
                    Contains("climb_rate_mps"));
  CHECK(pathDuration(g, {}) == 0.0);
  CHECK(pathDuration(g, {RobotPose(1, 2, 0, 3)}) == 0.0);
  CHECK_THROWS_WITH(pathDuration(g, {RobotPose(), RobotPose(kNaN, 0, 0, 0)}),
                    Contains("not finite"));
}

TEST_CASE("pathLength of empty, single and non-finite paths", "[planning][edges]") {
  CHECK(pathLength({}) == 0.0);
  CHECK(pathLength({RobotPose(5, 5, 5, 0)}) == 0.0);
  CHECK(pathLength({RobotPose(0, 0, 0, 0), RobotPose(3, 4, 0, 0), RobotPose(3, 4, 12, 0)}) ==
        Approx(17.0));
  CHECK_THROWS_WITH(pathLength({RobotPose(), RobotPose(0, kNaN, 0, 0)}),
                    Contains("waypoint 1") && Contains("not finite"));
}

TEST_CASE("timedPath names bad steps and poses, handles empty and zero-length paths",
          "[planning][edges]") {
  const RobotModel g = RobotModel::ground();
  CHECK(timedPath(g, {}).empty());
  const auto one = timedPath(g, {RobotPose(1, 2, 0, 0.5)});
  REQUIRE(one.size() == 1);
  CHECK(one[0].t_s == 0.0);
  CHECK(one[0].pose.x == 1.0);
  // A half turn in place, rows every 0.2 rad at most: ceil(pi / 0.2) = 16 rows after the start,
  // pi / 0.785 s in all.
  const auto turn = timedPath(g, {RobotPose(0, 0, 0, 0), RobotPose(0, 0, 0, kPi)});
  CHECK(turn.size() == 17);
  CHECK(turn.back().t_s == Approx(kPi / 0.785));
  CHECK_THROWS_WITH(timedPath(g, {RobotPose(), RobotPose(1, 0, 0, 0)}, 0.0),
                    Contains("max_dyaw_rad"));
  CHECK_THROWS_WITH(timedPath(g, {RobotPose(), RobotPose(1, 0, 0, 0)}, kNaN),
                    Contains("max_dyaw_rad"));
  // 1e-300 rad per row: the row count overflowed int (undefined behaviour, then a loop of 2^31
  // rows or none).
  CHECK_THROWS_WITH(timedPath(g, {RobotPose(), RobotPose(0, 0, 0, 1.0)}, 1e-300),
                    Contains("max_dyaw_rad"));
  CHECK_THROWS_WITH(timedPath(g, {RobotPose(), RobotPose(kNaN, 0, 0, 0)}),
                    Contains("waypoint 1") && Contains("not finite"));
  RobotModel stuck = g;
  stuck.limits.yaw_rate_radps = 0.0;
  CHECK_THROWS_WITH(timedPath(stuck, {RobotPose(), RobotPose(0, 0, 0, 1.0)}),
                    Contains("yaw_rate_radps"));
}

TEST_CASE("sensingPoses names zero, negative and tiny spacings instead of hanging",
          "[planning][edges]") {
  const RobotModel g = RobotModel::ground();
  const Waypoints path = {RobotPose(0, 0, 0, 0), RobotPose(7, 0, 0, 0)};
  // Hand-worked: 7 m straight at 0.5 m/s, a pose every 3 m: at 3 m (6 s), 6 m (12 s), and the
  // goal (14 s).
  const auto s = sensingPoses(g, path, 3.0, 50.0);
  REQUIRE(s.size() == 3);
  CHECK(s[0].pose.x == Approx(3.0));
  CHECK(s[0].t_s == Approx(6.0));
  CHECK(s[1].pose.x == Approx(6.0));
  CHECK(s[2].t_s == Approx(14.0));
  // Spacing 0 (or negative) never advanced: an endless loop appending poses.
  CHECK_THROWS_WITH(sensingPoses(g, path, 0.0, 50.0), Contains("spacing_m"));
  CHECK_THROWS_WITH(sensingPoses(g, path, -1.0, 50.0), Contains("spacing_m"));
  CHECK_THROWS_WITH(sensingPoses(g, path, kNaN, 50.0), Contains("spacing_m"));
  CHECK_THROWS_WITH(sensingPoses(g, path, 1e-300, 50.0), Contains("spacing_m"));
  CHECK_THROWS_WITH(sensingPoses(g, path, 3.0, 0.0), Contains("turn_deg"));
  CHECK_THROWS_WITH(sensingPoses(g, path, 3.0, kNaN), Contains("turn_deg"));
  // Empty and single-pose paths: nothing, or the pose itself at t = 0.
  CHECK(sensingPoses(g, {}, 3.0, 50.0).empty());
  const auto single = sensingPoses(g, {RobotPose(1, 1, 0, 0)}, 3.0, 50.0);
  REQUIRE(single.size() == 1);
  CHECK(single[0].t_s == 0.0);
  CHECK_THROWS_WITH(sensingPoses(g, {RobotPose(kNaN, 0, 0, 0)}, 3.0, 50.0), Contains("not finite"));
}

TEST_CASE("sensingCeilingM names a bad range and a beamless sensor", "[planning][edges]") {
  const RobotModel g = RobotModel::ground();
  const information::SensorModel rgbd = information::SensorModel::rgbd();
  // Hand-worked: the steepest beam after the 20 deg pitch down is the top row (elevation 22.8
  // deg, half a 2.4 deg row step below the 24 deg edge) at the outermost azimuth (29 - 1.45 =
  // 27.55 deg: the pitch lowers it least), world z = sin(el) cos(20) - cos(el) cos(az) sin(20);
  // half a row step is added back: 0.5 m + 3 m x sin(asin(z) + 1.2 deg) = 0.816 m.
  const double d = kPi / 180.0;
  const double z = std::sin(22.8 * d) * std::cos(20 * d) -
                   std::cos(22.8 * d) * std::cos(27.55 * d) * std::sin(20 * d);
  CHECK(sensingCeilingM(g, rgbd, 0.0, 3.0) ==
        Approx(0.5 + 3.0 * std::sin(std::asin(z) + 1.2 * d)).margin(1e-9));
  CHECK_THROWS_WITH(sensingCeilingM(g, rgbd, 0.0, kNaN), Contains("range_m"));
  CHECK_THROWS_WITH(sensingCeilingM(g, rgbd, 0.0, -1.0), Contains("range_m"));
  CHECK_THROWS_WITH(sensingCeilingM(g, rgbd, kNaN, 3.0), Contains("not finite"));
  information::SensorModel none;
  CHECK_THROWS_WITH(sensingCeilingM(g, none, 0.0, 3.0), Contains("S_directions"));
}

TEST_CASE("collision queries at non-finite and far poses", "[planning][edges]") {
  mapping::OccupancyMap map;
  const RobotModel g = RobotModel::ground();
  const CollisionChecker c(map, g);
  CHECK(!c.isValid(RobotPose(kNaN, 0, 0, 0)));
  CHECK(!c.isMotionValid(RobotPose(), RobotPose(0, kInf, 0, 0)));
  CHECK_THROWS_WITH(c.check(RobotPose(0, 0, kNaN, 0)), Contains("not finite"));
  // Beyond the key range every cell is unknown: an obstacle by default.
  CHECK(!c.isValid(RobotPose(1e300, 0, 0, 0)));
  CHECK(c.check(RobotPose(1e7, 0, 0, 0)).status == CollisionStatus::kUnknown);
  CHECK_THROWS_WITH(FreeVolume(0.0), Contains("resolution_m"));
  CHECK_THROWS_WITH(FreeVolume(kNaN), Contains("resolution_m"));
  FreeVolume fv(0.1);
  CHECK_THROWS_WITH(fv.addBody(g, RobotPose(kNaN, 0, 0, 0)), Contains("not finite"));
  CHECK_THROWS_AS(fv.addBody(g, RobotPose(1e6, 0, 0, 0)), OutOfRange);
  CHECK_THROWS_AS(fv.addCell(mapping::VoxelKey(mapping::kKeyLimit, 0, 0)), OutOfRange);
  CHECK(!fv.contains(mapping::VoxelKey(3 * mapping::kKeyLimit, 0, 0)));
  CHECK(fv.empty());
  CollisionConfig cc;
  cc.motion_step_fraction = 0.0;
  CHECK_THROWS_WITH(CollisionChecker(map, g, cc), Contains("motion_step_fraction"));
}

TEST_CASE("Roadmap travel times for no goals, NaN goals and NaN starts", "[planning][edges]") {
  RoadmapConfig rc;
  rc.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-5, -5, 0), Eigen::Vector3d(5, 5, 0));
  rc.ground_z_m = 0.0;
  rc.initial_samples = 50;
  Roadmap rm(RobotModel::ground(), rc);
  const OpenSpace open;
  (void)rm.growStep(open);
  CHECK(rm.travelTimes(open, RobotPose(), {}).empty());
  RoadmapConfig many = rc;
  many.num_threads = 100000;
  CHECK_THROWS_WITH(many.validate(), Contains("num_threads"));
  CHECK_THROWS_WITH(rm.travelTimes(open, RobotPose(kNaN, 0, 0, 0), {RobotPose()}),
                    Contains("start pose is not finite"));
  const auto r = rm.travelTimes(open, RobotPose(), {RobotPose(kNaN, 0, 0, 0)});
  REQUIRE(r.size() == 1);
  CHECK(r[0].status != ReachStatus::kReached);
  CHECK(!r[0].reason.empty());
  // A goal at the start itself: reached at once (a pure turn of 0 rad takes 0 s).
  const auto z = rm.travelTimes(open, RobotPose(1, 1, 0, 0), {RobotPose(1, 1, 0, 0)});
  REQUIRE(z.size() == 1);
  CHECK(z[0].status == ReachStatus::kReached);
  CHECK(z[0].duration_s == Approx(0.0).margin(1e-9));
  // An empty path is no path; simplify returns invalid or short input unchanged.
  CHECK(!rm.pathValid(open, {}));
  CHECK(!rm.pathValid(open, {RobotPose(), RobotPose(kNaN, 0, 0, 0)}));
  CHECK(rm.simplify(open, {}).empty());
}

TEST_CASE("expectedVisible of no cells, of a hand-worked corridor, from outside the key range",
          "[planning][edges]") {
  mapping::OccupancyMap map;
  // Known-free cells x = 1..19 (log-odds -2, p = 1 / (1 + e^2)) between the sensor's cell and a
  // target 2 m ahead: the ray reaches it with probability (1 - p)^19.
  for (int x = 1; x < 20; ++x) map.setLogOdds(mapping::VoxelKey(x, 0, 0), -2.0f);
  const ViewPoseTable table(RobotModel::ground(), information::SensorModel::rgbd(), {});
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(0.05, 0.05, 0.05);
  size_t inside = 99;
  CHECK(table.expectedVisible(map, SensorPose(T), {}, &inside) == 0.0);
  CHECK(inside == 0);
  const double p = 1.0 / (1.0 + std::exp(2.0));
  CHECK(table.expectedVisible(map, SensorPose(T), {mapping::VoxelKey(20, 0, 0)}, &inside) ==
        Approx(std::pow(1.0 - p, 19)).epsilon(1e-5));
  CHECK(inside == 1);
  ViewPoseTable writable(RobotModel::ground(), information::SensorModel::rgbd(), {});
  CHECK_THROWS_WITH(writable.setGroundHeight(kNaN), Contains("z_m is not finite"));
  Pose far = Pose::Identity();
  far.translation().x() = 1e6;
  CHECK_THROWS_AS(table.expectedVisible(map, SensorPose(far), {mapping::VoxelKey(20, 0, 0)}),
                  OutOfRange);
}

TEST_CASE("Planner names non-finite failures and poses", "[planning][edges]") {
  PlannerConfig pc;
  pc.sensing_spacing_m = 0.0;
  CHECK_THROWS_WITH(pc.validate(), Contains("sensing_spacing_m"));
  pc = PlannerConfig{};
  Planner p(pc);
  CHECK_THROWS_WITH(p.reportFailure(Eigen::Vector3d(kNaN, 0, 0)), Contains("goal_position"));
  CHECK_THROWS_WITH(p.addTraversed(RobotPose(kNaN, 0, 0, 0)), Contains("not finite"));
  mapping::OccupancyMap map;
  CHECK_THROWS_WITH(p.plan(map, RobotPose(0, kNaN, 0, 0)), Contains("not finite"));
  CHECK_THROWS_WITH(p.plan(map, RobotPose(1e7, 0, 0, 0)), Contains("outside the map's key range"));
  FrontierConfig fc;
  fc.cluster_radius_m = kNaN;
  CHECK_THROWS_WITH(fc.validate(), Contains("cluster_radius_m"));
  // An empty map has no frontier: a status, not an exception.
  FrontierTracker ft;
  const FrontierUpdate u = ft.update(map);
  CHECK(ft.numFrontierCells() == 0);
  CHECK(ft.clusters().empty());
  CHECK(u.clusters_added.empty());
  CHECK(!ft.isFrontier(mapping::VoxelKey(4 * mapping::kKeyLimit, 0, 0)));
  CHECK_THROWS_AS(policyFromString("greedy"), InvalidArgument);
  CHECK_THROWS_WITH(robotKindFromString("boat"), Contains("boat"));
}
