// The planner end to end on hand-built maps whose answer is known by construction: ranking
// picks the frontier with more to see, the frontier policy the nearest, the termination reasons,
// the sensing-pose rules (Sect. VI-C) and durations by hand, shared candidates across policies,
// determinism, and map conditioning for planning.
#include <catch2/catch.hpp>
#include <cmath>

#include "csqmi/core/error.hpp"
#include "csqmi/planning/planner.hpp"

using namespace csqmi;
using namespace csqmi::planning;
namespace mp = csqmi::mapping;
using Catch::Matchers::Contains;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Sets every cell whose centre lies in [lo, hi) (metres) to `logodds`.
void fillBox(mp::OccupancyMap& map, Eigen::Vector3d lo, Eigen::Vector3d hi, float logodds) {
  const double r = map.resolution();
  for (double z = lo.z() + r / 2; z < hi.z(); z += r)
    for (double y = lo.y() + r / 2; y < hi.y(); y += r)
      for (double x = lo.x() + r / 2; x < hi.x(); x += r)
        map.setLogOdds(map.coordToKey({x, y, z}), logodds);
}

constexpr float kFree = -3.4f, kOcc = 3.4f;

// A corridor x in [-6, 6), y in [-1, 1), z in [0, 1.5) between occupied floor, ceiling and side
// walls. Left end (x = -6): one layer of unknown cells, then an occupied wall: little to learn.
// Right end (x = 6): open into unknown space: much to learn.
mp::OccupancyMap corridorMap() {
  mp::MapConfig cfg;
  cfg.occupancy = planningOccupancy();
  mp::OccupancyMap map(cfg);
  fillBox(map, {-5.9, -1.0, 0.0}, {6.0, 1.0, 1.5}, kFree);
  fillBox(map, {-6.2, -1.2, -0.1}, {6.0, 1.2, 0.0}, kOcc);  // floor
  fillBox(map, {-6.2, -1.2, 1.5}, {6.0, 1.2, 1.6}, kOcc);   // ceiling
  fillBox(map, {-6.2, -1.2, 0.0}, {6.0, -1.0, 1.5}, kOcc);  // side walls
  fillBox(map, {-6.2, 1.0, 0.0}, {6.0, 1.2, 1.5}, kOcc);
  fillBox(map, {-6.2, -1.0, 0.0}, {-6.0, 1.0, 1.5}, kOcc);  // end wall behind the unknown layer
  return map;
}

PlannerConfig smallConfig(Policy policy) {
  PlannerConfig c;
  c.robot = RobotModel::ground(0.5);
  c.policy = policy;
  c.roadmap.initial_samples = 600;
  c.roadmap.samples_per_step = 100;
  c.num_threads = 2;
  c.min_information_nats = 1.0;
  return c;
}

bool sameCandidates(const PlanResult& a, const PlanResult& b) {
  if (a.candidates.size() != b.candidates.size()) return false;
  for (size_t i = 0; i < a.candidates.size(); ++i) {
    const Candidate &x = a.candidates[i], &y = b.candidates[i];
    if (x.cluster_id != y.cluster_id || x.status != y.status || x.goal.x != y.goal.x ||
        x.goal.y != y.goal.y || x.goal.yaw_rad != y.goal.yaw_rad) {
      return false;
    }
    // Durations before simplification are the roadmap's; simplification depends on the ranking.
    if (!x.simplified && !y.simplified && x.status == CandidateStatus::kRanked &&
        x.duration_s != y.duration_s) {
      return false;
    }
  }
  return true;
}
}  // namespace

TEST_CASE("durations by hand: ground turn then drive, aerial max of the limits") {
  const RobotModel g = RobotModel::ground();
  // From (0,0) facing +x to (0,3) facing +y: turn 90 deg (pi/2 / 0.785 s), drive 3 m (6 s).
  const Waypoints p{RobotPose(0, 0, 0, 0), RobotPose(0, 3, 0, kPi / 2)};
  CHECK(pathDuration(g, p) == Approx(kPi / 2 / 0.785 + 6.0));
  // Then to (3, 3) facing -x: turn -90 (2 s), drive 3 m, turn 180 deg at the goal.
  const Waypoints q{RobotPose(0, 0, 0, 0), RobotPose(0, 3, 0, 0), RobotPose(3, 3, 0, kPi)};
  CHECK(pathDuration(g, q) == Approx(kPi / 2 / 0.785 + 6.0 + kPi / 2 / 0.785 + 6.0 + kPi / 0.785));
  CHECK(pathLength(q) == Approx(6.0));
  RobotModel a = RobotModel::aerial();
  // 4 m forward and 1.5 m up: max(sqrt(16 + 2.25) / 0.5, 1.5 / 0.3, 0) = 8.54 s.
  const Waypoints f{RobotPose(0, 0, 1, 0), RobotPose(4, 0, 2.5, 0)};
  CHECK(pathDuration(a, f) == Approx(std::sqrt(18.25) / 0.5));
  // Straight up 1.5 m: climb-limited, 5 s.
  const Waypoints up{RobotPose(0, 0, 1, 0), RobotPose(0, 0, 2.5, 0)};
  CHECK(pathDuration(a, up) == Approx(5.0));
  // The timed path ends at the same time and its speeds stay within the limits.
  const auto rows = timedPath(g, q, 0.1);
  CHECK(rows.back().t_s == Approx(pathDuration(g, q)));
  for (size_t i = 1; i < rows.size(); ++i) {
    const double dt = rows[i].t_s - rows[i - 1].t_s;
    REQUIRE(dt > 0.0);
    const double v =
        std::hypot(rows[i].pose.x - rows[i - 1].pose.x, rows[i].pose.y - rows[i - 1].pose.y) / dt;
    const double w = std::abs(angleDiff(rows[i - 1].pose.yaw_rad, rows[i].pose.yaw_rad)) / dt;
    CHECK(v <= 0.5 + 1e-9);
    CHECK(w <= 0.785 + 1e-9);
    CHECK(std::abs(angleDiff(rows[i - 1].pose.yaw_rad, rows[i].pose.yaw_rad)) <= 0.1 + 1e-9);
  }
}

TEST_CASE("sensing poses: one every 3 m of travel or 50 deg of turn, and the goal") {
  const RobotModel g = RobotModel::ground();
  // 7 m straight ahead: poses at 3 m and 6 m, then the goal at 7 m.
  const Waypoints straight{RobotPose(0, 0, 0, 0), RobotPose(7, 0, 0, 0)};
  auto s = sensingPoses(g, straight, 3.0, 50.0);
  REQUIRE(s.size() == 3);
  CHECK(s[0].pose.x == Approx(3.0));
  CHECK(s[1].pose.x == Approx(6.0));
  CHECK(s[2].pose.x == Approx(7.0));
  CHECK(s[0].t_s == Approx(6.0));
  CHECK(s[2].t_s == Approx(14.0));
  // A 90 deg turn in place first: a pose once the heading has turned 50 deg, then every 3 m.
  const Waypoints turn{RobotPose(0, 0, 0, 0), RobotPose(0, 4, 0, kPi / 2)};
  s = sensingPoses(g, turn, 3.0, 50.0);
  REQUIRE(s.size() == 3);
  CHECK(s[0].pose.x == Approx(0.0).margin(1e-9));
  CHECK(s[0].pose.yaw_rad * 180 / kPi == Approx(50.0).margin(3.0));  // on a 0.05 rad grid
  CHECK(s[1].pose.y == Approx(3.0));
  CHECK(s[2].pose.y == Approx(4.0));
  // Times increase.
  for (size_t i = 1; i < s.size(); ++i) CHECK(s[i].t_s > s[i - 1].t_s);
}

TEST_CASE("conditioning an OctoMap-clamped map keeps states and moves the bounds") {
  mp::OccupancyMap octo;  // OctoMap defaults: clamp 0.1192 / 0.971
  const mp::LogOddsParams lo(octo.config().occupancy);
  octo.setLogOdds({0, 0, 0}, lo.min);
  octo.setLogOdds({1, 0, 0}, lo.max);
  octo.setLogOdds({2, 0, 0}, 0.2f);
  octo.setLogOdds({3, 0, 0}, -0.3f);
  std::string note;
  const mp::OccupancyMap p = conditionForPlanning(octo, planningOccupancy(), &note);
  CHECK(p.probability({0, 0, 0}) == Approx(0.03).epsilon(1e-5));
  CHECK(p.probability({1, 0, 0}) == Approx(0.97).epsilon(1e-5));
  CHECK(p.state({2, 0, 0}) == mp::CellState::kOccupied);
  CHECK(p.state({3, 0, 0}) == mp::CellState::kFree);
  CHECK(*p.findLogOdds({3, 0, 0}) == -0.3f);
  CHECK(p.numKnown() == 4);
  CHECK(note.find("0.1192") != std::string::npos);
  std::string none;
  (void)conditionForPlanning(p, planningOccupancy(), &none);
  CHECK(none.empty());
}

TEST_CASE("the information policies refuse an OctoMap-clamped map and name the remedy") {
  // The corridor's cells in a map with OctoMap's clamping (clamp_min 0.1192 > gamma 0.1).
  const mp::OccupancyMap planning_map = corridorMap();
  mp::OccupancyMap octo;
  planning_map.forEachKnown([&](const mp::VoxelKey& k, float v) { octo.setLogOdds(k, v); });
  const RobotPose start(-4.0, 0.0, 0.0, 0.0);
  for (Policy policy : {Policy::kCsqmi, Policy::kMi}) {
    Planner p(smallConfig(policy));
    CHECK_THROWS_WITH(p.plan(octo, start), Contains("clamp_min 0.1192") &&
                                               Contains("conditionForPlanning"));
  }
  // Nearest frontier evaluates no information: it plans on the map as it is.
  Planner frontier(smallConfig(Policy::kFrontier));
  CHECK(frontier.plan(octo, start).status == PlanStatus::kPlanned);
  // After conditioning, CSQMI plans.
  Planner csqmi(smallConfig(Policy::kCsqmi));
  const mp::OccupancyMap conditioned = conditionForPlanning(octo, planningOccupancy());
  CHECK(csqmi.plan(conditioned, start).status == PlanStatus::kPlanned);
}

TEST_CASE("CSQMI picks the frontier with more to learn, nearest frontier the nearer one") {
  mp::OccupancyMap map = corridorMap();
  // The robot at x = -0.5 faces -x: the left end (little to learn) is nearer and needs no turn.
  const RobotPose start(-0.5, 0.0, 0.0, kPi);
  Planner csqmi(smallConfig(Policy::kCsqmi));
  Planner nearest(smallConfig(Policy::kFrontier));
  Planner mi(smallConfig(Policy::kMi));
  const PlanResult a = csqmi.plan(map, start);
  const PlanResult b = nearest.plan(map, start);
  const PlanResult c = mi.plan(map, start);
  REQUIRE(a.status == PlanStatus::kPlanned);
  REQUIRE(b.status == PlanStatus::kPlanned);
  REQUIRE(c.status == PlanStatus::kPlanned);
  const Candidate& ca = *a.chosenCandidate();
  const Candidate& cb = *b.chosenCandidate();
  const Candidate& cc = *c.chosenCandidate();
  INFO("csqmi goal " << ca.goal.x << " info " << ca.information_nats << " D " << ca.duration_s
                     << "; nearest goal " << cb.goal.x << " D " << cb.duration_s << "; mi goal "
                     << cc.goal.x);
  CHECK(ca.cluster_centroid.x() > 5.0);   // the open end
  CHECK(cc.cluster_centroid.x() > 5.0);   // MI agrees
  CHECK(cb.cluster_centroid.x() < -5.0);  // the near, closed end
  // The nearest-frontier choice has the smallest duration among the ranked candidates.
  for (const Candidate& x : b.candidates) {
    if (x.status == CandidateStatus::kRanked) CHECK(cb.duration_s <= x.duration_s + 1e-9);
  }
  // All policies rank the same candidates; only the choice differs.
  CHECK(sameCandidates(a, b));
  CHECK(sameCandidates(a, c));
  // Alg. 1 keeps many beams per pose on a map with the planning clamping.
  CHECK(ca.beams_used > ca.beams_total / 4);
  // The chosen path stays in the corridor's free space (hand check of the geometry).
  for (const TimedPose& t : a.motion) {
    CHECK(std::abs(t.pose.y) < 1.0 - 0.27 + 1e-6);
    CHECK(t.pose.x > -5.9 + 0.27 - 1e-6);
  }
}

TEST_CASE("the same seed gives the same plan and threads do not change it") {
  mp::OccupancyMap map = corridorMap();
  const RobotPose start(0.0, 0.0, 0.0, 0.0);
  PlannerConfig c1 = smallConfig(Policy::kCsqmi);
  PlannerConfig c2 = c1;
  c2.num_threads = 1;
  Planner p1(c1), p2(c1), p3(c2);
  const PlanResult a = p1.plan(map, start), b = p2.plan(map, start), c = p3.plan(map, start);
  REQUIRE(a.chosen >= 0);
  CHECK(a.chosen == b.chosen);
  CHECK(a.chosen == c.chosen);
  CHECK(sameCandidates(a, b));
  CHECK(sameCandidates(a, c));
  for (size_t i = 0; i < a.candidates.size(); ++i) {
    const double x = a.candidates[i].information_nats, y = c.candidates[i].information_nats;
    CHECK(((std::isnan(x) && std::isnan(y)) || x == y));
  }
}

TEST_CASE("termination reasons: no frontiers, nothing reachable, below the threshold") {
  mp::MapConfig cfg;
  cfg.occupancy = planningOccupancy();
  {
    // A closed, fully known room: no unknown cell next to a free one.
    mp::OccupancyMap room(cfg);
    fillBox(room, {-1.2, -1.2, -0.1}, {1.2, 1.2, 1.6}, kOcc);
    fillBox(room, {-1.0, -1.0, 0.0}, {1.0, 1.0, 1.5}, kFree);
    Planner p(smallConfig(Policy::kCsqmi));
    const PlanResult r = p.plan(room, RobotPose(0, 0, 0, 0));
    CHECK(r.status == PlanStatus::kNoFrontiers);
    CHECK(r.chosen == -1);
    CHECK(r.frontier_cells == 0);
  }
  {
    // The same room, and a second closed room beyond a solid wall with an unknown pocket: its
    // frontier is visible from poses in that room, none of which can be reached.
    mp::OccupancyMap two(cfg);
    fillBox(two, {-1.2, -1.2, -0.1}, {5.2, 1.2, 1.6}, kOcc);
    fillBox(two, {-1.0, -1.0, 0.0}, {1.0, 1.0, 1.5}, kFree);
    fillBox(two, {1.6, -1.0, 0.0}, {5.0, 1.0, 1.5}, kFree);
    for (double z = 0.45; z < 0.9; z += 0.1)
      for (double y = -0.35; y < 0.4; y += 0.1) two.eraseCell(two.coordToKey({4.85, y, z}));
    Planner p(smallConfig(Policy::kCsqmi));
    const PlanResult r = p.plan(two, RobotPose(0, 0, 0, 0));
    CHECK(r.status == PlanStatus::kNoReachableViewPose);
    CHECK(r.frontier_cells > 0);
    size_t unreachable = 0;
    for (const Candidate& c : r.candidates)
      unreachable += c.status == CandidateStatus::kUnreachable;
    CHECK(unreachable > 0);
  }
  {
    PlannerConfig c = smallConfig(Policy::kCsqmi);
    c.min_information_nats = 1e9;
    Planner p(c);
    mp::OccupancyMap map = corridorMap();
    const PlanResult r = p.plan(map, RobotPose(0, 0, 0, 0));
    CHECK(r.status == PlanStatus::kBelowThreshold);
    CHECK(r.reason.find("below") != std::string::npos);
  }
}

TEST_CASE("bad input to the planner is an exception with a message") {
  mp::OccupancyMap map = corridorMap();
  Planner p(smallConfig(Policy::kCsqmi));
  CHECK_THROWS_AS(p.plan(map, RobotPose(std::nan(""), 0, 0, 0)), InvalidArgument);
  CHECK_THROWS_AS(p.plan(map, RobotPose(1e9, 0, 0, 0)), OutOfRange);
  // Inside the occupied side wall.
  CHECK_THROWS_WITH(p.plan(map, RobotPose(0.0, 1.1, 0.0, 0)), Catch::Contains("occupied"));
  PlannerConfig bad;
  bad.gamma = 2.0;
  CHECK_THROWS_WITH(Planner(bad), Catch::Contains("gamma"));
  CHECK_THROWS_AS(policyFromString("greedy"), InvalidArgument);
}

TEST_CASE("sensing ceiling of a ground robot by hand") {
  RobotModel r = RobotModel::ground();
  r.mount.R_t_S = Eigen::Vector3d(0.1, 0.0, 0.5);
  // One beam 10 deg above the axis, level mount: height + sin(10 deg) * range, no row spread.
  information::SensorModel one;
  one.S_directions = {Eigen::Vector3d(std::cos(10 * kPi / 180), 0.0, std::sin(10 * kPi / 180))};
  r.mount.pitch_rad = 0.0;
  CHECK(sensingCeilingM(r, one, 0.2, 3.0) == Approx(0.2 + 0.5 + 3.0 * std::sin(10 * kPi / 180)));
  // Pitched 30 deg down: the beam points 20 deg down, the ceiling is the sensor's height.
  r.mount.pitch_rad = 30 * kPi / 180;
  CHECK(sensingCeilingM(r, one, 0.2, 3.0) == Approx(0.7));
  // Two rows at +-10 deg, pitched 5 deg down: top beam at +5 deg plus half the 20 deg row step.
  information::SensorModel two;
  two.S_directions = {one.S_directions[0],
                      Eigen::Vector3d(std::cos(10 * kPi / 180), 0.0, -std::sin(10 * kPi / 180))};
  r.mount.pitch_rad = 5 * kPi / 180;
  CHECK(sensingCeilingM(r, two, 0.0, 4.0) == Approx(0.5 + 4.0 * std::sin(15 * kPi / 180)));
}

TEST_CASE("a ground robot ignores frontiers above its sensing ceiling") {
  // A closed room 0..3 m high whose only unknown cells form a pocket in the wall at 1.6-1.9 m,
  // far above what the 20 deg-down camera at 0.5 m can see from within 3 m (0.71 m): no
  // frontier with the band on, a frontier with it off.
  mp::MapConfig cfg;
  cfg.occupancy = planningOccupancy();
  mp::OccupancyMap room(cfg);
  fillBox(room, {-2.2, -2.2, -0.1}, {2.2, 2.2, 3.1}, kOcc);
  fillBox(room, {-2.0, -2.0, 0.0}, {2.0, 2.0, 3.0}, kFree);
  for (double z = 1.65; z < 1.9; z += 0.1)
    for (double y = -0.35; y < 0.4; y += 0.1) room.eraseCell(room.coordToKey({2.05, y, z}));
  PlannerConfig c;
  c.robot = RobotModel::ground();
  Planner on(c);
  const PlanResult a = on.plan(room, RobotPose(0, 0, 0, 0));
  CHECK(a.frontier_cells == 0);
  CHECK(a.status == PlanStatus::kNoFrontiers);
  c.limit_frontiers_to_sensing = false;
  Planner off(c);
  const PlanResult b = off.plan(room, RobotPose(0, 0, 0, 0));
  CHECK(b.frontier_cells == 24);               // the pocket's 3 x 8 cells
  CHECK(b.status == PlanStatus::kNoViewPose);  // and no pose can see it
}
