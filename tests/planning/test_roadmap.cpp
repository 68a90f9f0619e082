// Tests of csqmi::planning::Roadmap against independent oracles: a grid search on analytic worlds
// (grid_search.hpp), a dense analytic re-check of every returned path, and OMPL's RRTConnect as a
// single-query reference.
#include <catch2/catch.hpp>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "analytic_worlds.hpp"
#include "csqmi/core/error.hpp"
#include "csqmi/planning/roadmap.hpp"
#include "csqmi/planning/robot.hpp"
#include "grid_search.hpp"
#include "test_support.hpp"

namespace {

using csqmi::RobotPose;
using csqmi::planning::BodyShape;
using csqmi::planning::ReachStatus;
using csqmi::planning::Roadmap;
using csqmi::planning::RoadmapConfig;
using csqmi::planning::RobotKind;
using csqmi::planning::RobotModel;
using csqmi::planning::TravelResult;
using csqmi::planning::ValidityOracle;
using csqmi::planning::Waypoints;

constexpr double kInf = std::numeric_limits<double>::infinity();

using namespace csqmi::test::analytic;  // AnalyticWorld, the worlds, configFor, sampleGoals

/// Dense independent re-check of a path: the motion timedPath() describes, sampled every 2.5 mm
/// and 0.5 deg, against the world's closed-form test with the body 1 mm smaller (the oracle
/// samples every 1 cm; a body sweeping past a corner between samples penetrates < 0.1 mm).
bool denseCollisionFree(const AnalyticWorld& w, const Waypoints& wp) {
  const auto rows = csqmi::planning::timedPath(w.robot(), wp, 2.0 * kDeg);
  if (rows.empty()) return false;
  if (w.collides(rows.front().pose, 1e-3)) return false;
  for (size_t i = 1; i < rows.size(); ++i) {
    const RobotPose& a = rows[i - 1].pose;
    const RobotPose& b = rows[i].pose;
    const double dyaw = csqmi::angleDiff(a.yaw_rad, b.yaw_rad);
    const int n =
        std::max({1, static_cast<int>(std::ceil((b.position() - a.position()).norm() / 0.0025)),
                  static_cast<int>(std::ceil(std::abs(dyaw) / (0.5 * kDeg)))});
    for (int k = 1; k <= n; ++k) {
      const double f = static_cast<double>(k) / n;
      const Vec3 p = a.position() + f * (b.position() - a.position());
      if (w.collides(RobotPose(p.x(), p.y(), p.z(), a.yaw_rad + f * dyaw), 1e-3)) return false;
    }
  }
  return true;
}

bool samePose(const RobotPose& a, const RobotPose& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z && a.yaw_rad == b.yaw_rad;
}

/// Grid oracle on a world: cells valid at every heading (one test for rotation-invariant bodies,
/// every 5 deg over a half turn for a box), motions by the world's own motion check.
csqmi::test::GridSearch makeGrid(const AnalyticWorld& w) {
  csqmi::test::GridSpec spec;
  spec.resolution_m = 0.1;
  const bool ground = w.robot().kind == RobotKind::kGround;
  spec.three_d = !ground;
  spec.bounds = w.space();
  if (!ground) {
    spec.bounds.min().z() = w.robot().min_altitude_m;
    spec.bounds.max().z() = w.robot().max_altitude_m;
  }
  spec.ground_z_m = 0.0;
  const bool invariant = w.robot().body.shape != BodyShape::kBox;
  auto cell_free = [&w, invariant](const Vec3& p) {
    if (invariant) return !w.collides(RobotPose(p.x(), p.y(), p.z(), 0.0));
    for (int k = 0; k < 36; ++k) {
      if (w.collides(RobotPose(p.x(), p.y(), p.z(), k * 5.0 * kDeg))) return false;
    }
    return true;
  };
  auto motion_free = [&w](const Vec3& a, const Vec3& b) {
    const double h = std::atan2(b.y() - a.y(), b.x() - a.x());
    return w.isMotionValid(RobotPose(a.x(), a.y(), a.z(), h), RobotPose(b.x(), b.y(), b.z(), h));
  };
  return csqmi::test::GridSearch(spec, cell_free, motion_free);
}

struct Comparison {
  size_t goals = 0, grid_reached = 0, roadmap_reached = 0, within = 0;
  size_t false_reached = 0;  // roadmap reached, grid did not
  size_t invalid_paths = 0, bad_durations = 0, bad_endpoints = 0, below_lower_bound = 0;
  std::vector<double> ratios;  // roadmap / grid, goals both reach
  [[nodiscard]] double fractionWithin() const {
    return grid_reached == 0 ? 0.0 : static_cast<double>(within) / grid_reached;
  }
  [[nodiscard]] double median() const {
    if (ratios.empty()) return 0.0;
    std::vector<double> r = ratios;
    std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
    return r[r.size() / 2];
  }
  [[nodiscard]] double max() const {
    return ratios.empty() ? 0.0 : *std::max_element(ratios.begin(), ratios.end());
  }
};

/// Roadmap travel times vs the grid oracle, and every returned path re-checked (tests 1 and 2).
Comparison compare(const AnalyticWorld& w, const std::vector<TravelResult>& res,
                   const RobotPose& start, const std::vector<RobotPose>& goals,
                   bool require_grid_superset = true) {
  Comparison c;
  c.goals = goals.size();
  auto grid = makeGrid(w);
  grid.solveFrom(start.position());
  const RobotModel& robot = w.robot();
  for (size_t i = 0; i < goals.size(); ++i) {
    const auto gp = grid.pathTo(goals[i].position());
    const TravelResult& r = res[i];
    const bool reached = r.status == ReachStatus::kReached;
    if (gp.reached) ++c.grid_reached;
    if (reached) {
      ++c.roadmap_reached;
      if (!denseCollisionFree(w, r.waypoints)) ++c.invalid_paths;
      if (!(std::abs(r.duration_s - csqmi::planning::pathDuration(robot, r.waypoints)) <= 1e-9))
        ++c.bad_durations;
      if (r.waypoints.size() < 2 || !samePose(r.waypoints.front(), start) ||
          !samePose(r.waypoints.back(), goals[i]))
        ++c.bad_endpoints;
      // Lower bound: straight-line distance at full speed.
      if (r.duration_s <
          (goals[i].position() - start.position()).norm() / robot.limits.speed_mps - 1e-9)
        ++c.below_lower_bound;
    }
    if (reached && !gp.reached && require_grid_superset) ++c.false_reached;
    if (gp.reached) {
      const double t_grid = csqmi::test::gridTravelTime(robot, gp, start, goals[i]);
      if (reached) {
        const double ratio = r.duration_s / t_grid;
        c.ratios.push_back(ratio);
        if (ratio <= 1.3) ++c.within;
        // CSQMI_ROADMAP_DEBUG=1 prints both paths of every goal beyond 1.3x.
        if (ratio > 1.3 && std::getenv("CSQMI_ROADMAP_DEBUG") != nullptr) {
          std::printf("  ratio %.3f goal (%.2f %.2f %.2f yaw %.2f) roadmap %.2f s grid %.2f s\n",
                      ratio, goals[i].x, goals[i].y, goals[i].z, goals[i].yaw_rad, r.duration_s,
                      t_grid);
          for (const auto& p : r.waypoints) std::printf("    rm (%.2f %.2f %.2f)\n", p.x, p.y, p.z);
          for (const auto& p : gp.waypoints(start, goals[i]))
            std::printf("    grid (%.2f %.2f %.2f)\n", p.x, p.y, p.z);
        }
      }
    }
  }
  return c;
}

void report(const char* name, const Comparison& c, const Roadmap& rm) {
  std::printf(
      "[roadmap] %-22s V=%zu E=%zu goals=%zu grid_reached=%zu roadmap_reached=%zu within1.3=%.3f "
      "median=%.3f max=%.3f\n",
      name, rm.numVertices(), rm.numEdges(), c.goals, c.grid_reached, c.roadmap_reached,
      c.fractionWithin(), c.median(), c.max());
}

void requireGood(const Comparison& c) {
  CHECK(c.invalid_paths == 0);
  CHECK(c.bad_durations == 0);
  CHECK(c.bad_endpoints == 0);
  CHECK(c.below_lower_bound == 0);
  CHECK(c.false_reached == 0);
  REQUIRE(c.grid_reached > 0);
  CHECK(c.fractionWithin() >= 0.95);
}

}  // namespace

// =============================================================================================

TEST_CASE("RoadmapConfig validate names every bad field", "[roadmap]") {
  RoadmapConfig c;
  c.k_neighbors = 0;
  c.max_edge_length_m = -1.0;
  c.focus_fraction = 2.0;
  c.bounds = Box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  try {
    c.validate();
    FAIL("validate() accepted a bad config");
  } catch (const csqmi::InvalidArgument& e) {
    const std::string what = e.what();
    CHECK(what.find("k_neighbors") != std::string::npos);
    CHECK(what.find("max_edge_length_m") != std::string::npos);
    CHECK(what.find("focus_fraction") != std::string::npos);
  }
  RoadmapConfig g;
  g.bounds = Box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  CHECK_THROWS_WITH(Roadmap(groundCylinder(), g), Catch::Contains("ground_z_m"));
  RoadmapConfig empty;  // default bounds are empty
  CHECK_THROWS_WITH(empty.validate(), Catch::Contains("bounds"));
}

TEST_CASE("grid oracle A star agrees with its Dijkstra and with a hand-worked corridor",
          "[roadmap][grid]") {
  // A 4 x 1 m corridor with a wall stub: free straight path, so the pulled path is the segment.
  AnalyticWorld w(groundCylinder(), Box(Vec3(0, 0, 0), Vec3(4, 1.2, 2.5)));
  auto grid = makeGrid(w);
  const Vec3 s(0.5, 0.6, 0), g(3.5, 0.6, 0);
  grid.solveFrom(s);
  const auto d = grid.pathTo(g);
  const auto a = grid.aStar(s, g);
  REQUIRE(d.reached);
  REQUIRE(a.reached);
  CHECK(d.grid_length_m == Approx(a.grid_length_m).epsilon(1e-12));
  CHECK(d.pulled.size() == 2);  // string-pulled to the straight segment
  CHECK(d.grid_length_m == Approx(3.0).margin(0.1));
  // Blocked: a wall across the corridor.
  AnalyticWorld blocked = w;
  blocked.addBox({2.0, 0, 0}, {2.2, 1.2, 2});
  auto gb = makeGrid(blocked);
  CHECK_FALSE(gb.aStar(s, g).reached);
}

TEST_CASE("travel times are the exact optimum over the graph by brute force", "[roadmap]") {
  // A small graph in a 5 x 5 m room with a pillar: every simple path start -> vertices -> goal
  // (graph edges between vertices; start and goal joined to vertices within the connection radius
  // where the motion is valid; or the direct motion) is enumerated, its duration summed with
  // segmentDuration; the roadmap's time must be the minimum. Simple paths suffice: revisiting a
  // vertex never beats turning in place there.
  AnalyticWorld w(groundCylinder(), Box(Vec3(0, 0, 0), Vec3(5, 5, 2.5)));
  w.addPillar({2.5, 2.5, 0.6, 0, 2});
  RoadmapConfig cfg = configFor(w, 31);
  cfg.k_neighbors = 4;
  cfg.useful_cycle_attempts = 1;
  cfg.goal_connection_radius_m = 2.0;
  cfg.goal_connection_checks = 1000;  // no cap: every connection the brute force may use is tried
  Roadmap rm(w.robot(), cfg);
  rm.grow(w, 40);
  const auto pos = rm.vertexPositions();
  const auto segs = rm.edgeSegments();
  REQUIRE(pos.size() >= 15);
  std::vector<std::vector<size_t>> nb(pos.size());
  auto idOf = [&](const Vec3& p) {
    return static_cast<size_t>(std::find(pos.begin(), pos.end(), p) - pos.begin());
  };
  for (const auto& [a, b] : segs) {
    nb[idOf(a)].push_back(idOf(b));
    nb[idOf(b)].push_back(idOf(a));
  }
  const RobotModel& robot = w.robot();
  auto at = [&](size_t v) { return RobotPose(pos[v].x(), pos[v].y(), pos[v].z(), 0.0); };
  auto motionOk = [&](const RobotPose& a, const RobotPose& b) {
    RobotPose bb = b;
    bb.yaw_rad = std::atan2(b.y - a.y, b.x - a.x);
    return w.isMotionValid(a, bb);
  };
  const std::vector<RobotPose> starts{RobotPose(0.6, 0.6, 0, 0.0), RobotPose(4.3, 1.0, 0, 2.5)};
  const auto goals = sampleGoals(w, 12, 311, w.space());
  size_t compared = 0;
  for (const RobotPose& start : starts) {
    const auto res = rm.travelTimes(w, start, goals);
    for (size_t g = 0; g < goals.size(); ++g) {
      const RobotPose& goal = goals[g];
      double best = kInf;
      if ((goal.position() - start.position()).norm() <= cfg.goal_connection_radius_m &&
          motionOk(start, goal)) {
        best = csqmi::planning::segmentDuration(robot, start, goal, true);
      }
      std::vector<char> on(pos.size(), 0);
      // DFS with branch and bound; `cur` carries the heading the robot has at the vertex.
      std::function<void(size_t, const RobotPose&, double)> dfs =
          [&](size_t v, const RobotPose& cur, double t) {
            if (t >= best) return;
            if ((goal.position() - pos[v]).norm() <= cfg.goal_connection_radius_m &&
                motionOk(cur, goal)) {
              best = std::min(best, t + csqmi::planning::segmentDuration(robot, cur, goal, true));
            }
            for (size_t u : nb[v]) {
              if (on[u]) continue;
              RobotPose next = at(u);
              next.yaw_rad = std::atan2(next.y - cur.y, next.x - cur.x);
              on[u] = 1;
              dfs(u, next, t + csqmi::planning::segmentDuration(robot, cur, next, false));
              on[u] = 0;
            }
          };
      for (size_t v = 0; v < pos.size(); ++v) {
        if ((pos[v] - start.position()).norm() > cfg.goal_connection_radius_m) continue;
        if (!motionOk(start, at(v))) continue;
        RobotPose first = at(v);
        first.yaw_rad = std::atan2(first.y - start.y, first.x - start.x);
        on[v] = 1;
        dfs(v, first, csqmi::planning::segmentDuration(robot, start, first, false));
        on[v] = 0;
      }
      if (best == kInf) {
        CHECK(res[g].status != ReachStatus::kReached);
      } else {
        REQUIRE(res[g].status == ReachStatus::kReached);
        CHECK(res[g].duration_s == Approx(best).epsilon(0).margin(1e-9));
        ++compared;
      }
    }
  }
  CHECK(compared >= 20);
  // An empty roadmap still finds the direct motion (hand-worked duration) and reports the rest.
  Roadmap empty(w.robot(), cfg);
  const RobotPose s(0.6, 0.6, 0, 0.0), g1(2.0, 0.6, 0, kPi / 2), g2(4.4, 4.4, 0, 0.0);
  const auto r = empty.travelTimes(w, s, {g1, g2});
  REQUIRE(r[0].status == ReachStatus::kReached);
  // Heading 0 already: drive 1.4 m at 0.5 m/s, then turn 90 deg at 0.785 rad/s.
  CHECK(r[0].duration_s == Approx(1.4 / 0.5 + (kPi / 2) / 0.785).epsilon(1e-12));
  CHECK(r[0].waypoints.size() == 2);
  CHECK(r[1].status == ReachStatus::kNoConnection);
  CHECK_FALSE(r[1].reason.empty());
}

TEST_CASE("roadmap travel times within 1.3x of a grid search in rooms with doors", "[roadmap]") {
  const AnalyticWorld w = roomsWorld(groundCylinder());
  Roadmap rm(w.robot(), configFor(w));
  rm.growStep(w);
  const RobotPose start(1.0, 1.0, 0.0, 0.3);
  auto goals = sampleGoals(w, 70, 11, w.space());
  const auto closet = sampleGoals(w, 5, 12, Box(Vec3(12.7, 8.7, 0), Vec3(14.8, 10.8, 0)));
  goals.insert(goals.end(), closet.begin(), closet.end());
  const auto res = rm.travelTimes(w, start, goals);
  const Comparison c = compare(w, res, start, goals);
  report("rooms/ground", c, rm);
  requireGood(c);
  for (size_t i = goals.size() - closet.size(); i < goals.size(); ++i) {
    CHECK(res[i].status == ReachStatus::kNoConnection);
    CHECK_FALSE(res[i].reason.empty());
  }
  // A goal in collision is a status, not an exception.
  const auto bad = rm.travelTimes(w, start, {RobotPose(5.4, 5.0, 0.0, 0.0)});
  CHECK(bad[0].status == ReachStatus::kGoalInvalid);
  const auto bad_start = rm.travelTimes(w, RobotPose(5.4, 5.0, 0.0, 0.0), goals);
  CHECK(bad_start[0].status == ReachStatus::kStartInvalid);
}

TEST_CASE("roadmap travel times within 1.3x of a grid search in a maze", "[roadmap]") {
  const AnalyticWorld w = mazeWorld(groundCylinder(), 3);
  Roadmap rm(w.robot(), configFor(w, 2));
  rm.growStep(w);
  const RobotPose start(0.85, 0.85, 0.0, 1.0);
  const auto goals = sampleGoals(w, 70, 21, w.space());
  const auto res = rm.travelTimes(w, start, goals);
  const Comparison c = compare(w, res, start, goals);
  report("maze/ground", c, rm);
  requireGood(c);
}

TEST_CASE("roadmap travel times within 1.3x of a grid search among pillars", "[roadmap]") {
  const AnalyticWorld w = pillarWorld(groundCylinder(), 5);
  Roadmap rm(w.robot(), configFor(w, 3));
  rm.growStep(w);
  const RobotPose start(1.0, 1.0, 0.0, -2.0);
  const auto goals = sampleGoals(w, 70, 31, w.space());
  const auto res = rm.travelTimes(w, start, goals);
  const Comparison c = compare(w, res, start, goals);
  report("pillars/ground", c, rm);
  requireGood(c);
}

TEST_CASE("aerial roadmap flies over a wall and under a low ceiling within 1.3x of a 3D grid",
          "[roadmap]") {
  const AnalyticWorld w = aerialWorld(aerialSphere());
  Roadmap rm(w.robot(), configFor(w, 4));
  rm.growStep(w);
  const RobotPose start(1.0, 1.0, 1.0, 0.0);
  auto goals = sampleGoals(w, 60, 41, w.space());
  const auto sealed = sampleGoals(w, 4, 42, Box(Vec3(9.2, 7.2, 0.5), Vec3(11.3, 9.3, 1.7)));
  goals.insert(goals.end(), sealed.begin(), sealed.end());
  const auto res = rm.travelTimes(w, start, goals);
  const Comparison c = compare(w, res, start, goals);
  report("aerial/sphere", c, rm);
  requireGood(c);
  for (size_t i = goals.size() - sealed.size(); i < goals.size(); ++i) {
    CHECK(res[i].status != ReachStatus::kReached);
  }
  // Goals beyond the wall: the path climbs above 1.8 m to cross it.
  size_t crossed = 0;
  for (size_t i = 0; i < goals.size(); ++i) {
    if (res[i].status != ReachStatus::kReached || goals[i].x < 6.5) continue;
    double zmax = 0.0;
    for (const auto& p : res[i].waypoints) zmax = std::max(zmax, p.z);
    CHECK(zmax >= 1.8 - 1e-9);
    ++crossed;
  }
  CHECK(crossed > 5);
}

TEST_CASE("box bodies: every returned path is collision-free with its turns", "[roadmap]") {
  SECTION("ground box, turning in place") {
    const AnalyticWorld w = roomsWorld(groundBox());
    Roadmap rm(w.robot(), configFor(w, 5));
    rm.growStep(w);
    const RobotPose start(1.0, 1.0, 0.0, 0.3);
    const auto goals = sampleGoals(w, 50, 51, w.space());
    const auto res = rm.travelTimes(w, start, goals);
    // The grid's cells must be free at every heading, so the box may reach goals the grid
    // cannot (passages it crosses without turning): no superset requirement here.
    const Comparison c = compare(w, res, start, goals, false);
    report("rooms/ground-box", c, rm);
    CHECK(c.invalid_paths == 0);
    CHECK(c.bad_durations == 0);
    CHECK(c.bad_endpoints == 0);
    CHECK(c.fractionWithin() >= 0.95);
  }
  SECTION("aerial box, yawing while it flies") {
    const AnalyticWorld w = aerialWorld(aerialBox());
    Roadmap rm(w.robot(), configFor(w, 6));
    rm.growStep(w);
    const RobotPose start(1.0, 1.0, 1.0, 0.0);
    const auto goals = sampleGoals(w, 40, 61, w.space());
    const auto res = rm.travelTimes(w, start, goals);
    const Comparison c = compare(w, res, start, goals, false);
    report("aerial/box", c, rm);
    CHECK(c.invalid_paths == 0);
    CHECK(c.bad_durations == 0);
    CHECK(c.bad_endpoints == 0);
    CHECK(c.roadmap_reached > goals.size() / 2);
  }
}

TEST_CASE("roadmap reuse: invalidate removes a blocked door and keeps the rest", "[roadmap]") {
  const AnalyticWorld w = roomsWorld(groundCylinder());
  Roadmap rm(w.robot(), configFor(w, 7));
  rm.growStep(w);
  const RobotPose start(1.0, 1.0, 0.0, 0.3);
  const auto goals = sampleGoals(w, 70, 71, w.space());
  const auto before = rm.travelTimes(w, start, goals);

  // New obstacles across door B (the only way east) and the lower door of wall A.
  AnalyticWorld w2 = w;
  const Box block_b(Vec3(10.4, 4.8, 0), Vec3(11.0, 6.2, 2.0));
  const Box block_a(Vec3(5.1, 1.8, 0), Vec3(5.7, 3.2, 2.0));
  w2.addBox(block_b.min(), block_b.max());
  w2.addBox(block_a.min(), block_a.max());
  auto far = [&](const Vec3& p) {
    return block_b.exteriorDistance(p) > 1.5 && block_a.exteriorDistance(p) > 1.5;
  };
  const auto v_before = rm.vertexPositions();
  const size_t far_before =
      std::count_if(v_before.begin(), v_before.end(), [&](const Vec3& p) { return far(p); });
  const size_t e_before = rm.numEdges();
  // Re-validating against the unchanged world removes nothing.
  CHECK(rm.invalidate(w, {block_b, block_a}) == 0);
  CHECK(rm.numEdges() == e_before);
  const size_t removed = rm.invalidate(w2, {block_b, block_a});
  const auto v_after = rm.vertexPositions();
  const size_t far_after =
      std::count_if(v_after.begin(), v_after.end(), [&](const Vec3& p) { return far(p); });
  std::printf(
      "[roadmap] reuse: removed %zu (V %zu -> %zu, E %zu -> %zu), far vertices %zu -> %zu\n",
      removed, v_before.size(), v_after.size(), e_before, rm.numEdges(), far_before, far_after);
  CHECK(removed > 0);
  CHECK(far_after == far_before);
  for (const Vec3& p : v_after) {
    CHECK_FALSE(w2.collides(RobotPose(p.x(), p.y(), p.z(), 0.0)));
  }

  const auto after = rm.travelTimes(w2, start, goals);
  const Comparison c = compare(w2, after, start, goals);
  report("rooms/after-invalidate", c, rm);
  requireGood(c);
  size_t east = 0, rerouted = 0;
  for (size_t i = 0; i < goals.size(); ++i) {
    if (goals[i].x > 10.8) {
      ++east;
      CHECK(after[i].status == ReachStatus::kNoConnection);
    } else if (goals[i].x > 5.5 && before[i].status == ReachStatus::kReached &&
               after[i].status == ReachStatus::kReached) {
      // The middle room is reached through the upper door now. Away from the change the goal's
      // connections are the same and the graph only lost edges: never faster than before.
      const Vec3 g = goals[i].position();
      if (block_a.exteriorDistance(g) > 3.5 && block_b.exteriorDistance(g) > 3.5) {
        CHECK(after[i].duration_s >= before[i].duration_s - 1e-9);
      }
      if (after[i].duration_s > before[i].duration_s + 1e-6) ++rerouted;
    }
  }
  CHECK(east > 5);
  CHECK(rerouted > 3);
}

TEST_CASE("roadmap determinism: same seed gives the same graph and times on any thread count",
          "[roadmap]") {
  const AnalyticWorld w = roomsWorld(groundCylinder());
  const RobotPose start(1.0, 1.0, 0.0, 0.3);
  const auto goals = sampleGoals(w, 60, 81, w.space());
  auto run = [&](uint64_t seed, size_t threads) {
    RoadmapConfig cfg = configFor(w, seed);
    cfg.num_threads = threads;
    auto rm = std::make_unique<Roadmap>(w.robot(), cfg);
    rm->growStep(w);
    rm->growStep(w);  // a warm step too
    auto res = rm->travelTimes(w, start, goals);
    return std::make_pair(std::move(rm), std::move(res));
  };
  auto [a, ra] = run(9, 1);
  auto [b, rb] = run(9, 2);
  CHECK(a->numVertices() == b->numVertices());
  CHECK(a->numEdges() == b->numEdges());
  CHECK(a->vertexPositions() == b->vertexPositions());
  for (size_t i = 0; i < goals.size(); ++i) {
    CHECK(ra[i].status == rb[i].status);
    if (ra[i].status != ReachStatus::kReached) continue;
    CHECK(ra[i].duration_s == rb[i].duration_s);
    REQUIRE(ra[i].waypoints.size() == rb[i].waypoints.size());
    for (size_t k = 0; k < ra[i].waypoints.size(); ++k) {
      CHECK(samePose(ra[i].waypoints[k], rb[i].waypoints[k]));
    }
  }
  auto [c, rc] = run(10, 1);
  CHECK(c->numVertices() != a->numVertices());  // a different graph...
  const Comparison cmp = compare(w, rc, start, goals);
  report("rooms/seed-10", cmp, *c);
  requireGood(cmp);  // ...that still meets the 1.3x rule
}

namespace {

/// Delegates to a world and notes whether any call came from a thread other than the one that
/// built it (a relaxed flag: no synchronisation that could hide a race from ThreadSanitizer).
class ThreadNotingOracle final : public ValidityOracle {
 public:
  explicit ThreadNotingOracle(const ValidityOracle& world)
      : world_(world), owner_(std::this_thread::get_id()) {}
  bool isValid(const RobotPose& p) const override {
    note();
    return world_.isValid(p);
  }
  bool isMotionValid(const RobotPose& a, const RobotPose& b) const override {
    note();
    return world_.isMotionValid(a, b);
  }
  [[nodiscard]] bool calledFromOtherThreads() const { return other_.load(); }

 private:
  void note() const {
    if (std::this_thread::get_id() != owner_) other_.store(true, std::memory_order_relaxed);
  }
  const ValidityOracle& world_;
  std::thread::id owner_;
  mutable std::atomic<bool> other_{false};
};

/// Everything a roadmap computes in one scenario: grow, a focused grow, invalidate after a new
/// obstacle, travel times to `goals` and the simplified path of every reached goal.
struct RoadmapRun {
  std::vector<Vec3> vertices;
  std::vector<std::pair<Vec3, Vec3>> edges;
  size_t removed = 0;
  std::vector<TravelResult> results;
  std::vector<Waypoints> simplified;  // per goal (empty when not reached)
  bool other_threads = false;         // the oracle was called off the calling thread
};

RoadmapRun runScenario(const AnalyticWorld& w, const AnalyticWorld& changed, const Box& block,
                       const RobotPose& start, const std::vector<RobotPose>& goals, uint64_t seed,
                       size_t threads) {
  RoadmapConfig cfg = configFor(w, seed);
  cfg.num_threads = threads;
  Roadmap rm(w.robot(), cfg);
  const ThreadNotingOracle before(w), after(changed);
  rm.growStep(before);
  const std::vector<Box> focus{
      Box(start.position() - Vec3(2, 2, 1), start.position() + Vec3(3, 3, 1))};
  rm.growStep(before, &focus);
  RoadmapRun run;
  run.removed = rm.invalidate(after, {block});
  run.vertices = rm.vertexPositions();
  run.edges = rm.edgeSegments();
  run.results = rm.travelTimes(after, start, goals);
  for (const TravelResult& r : run.results) {
    run.simplified.push_back(r.status == ReachStatus::kReached ? rm.simplify(after, r.waypoints)
                                                               : Waypoints{});
  }
  run.other_threads = before.calledFromOtherThreads() || after.calledFromOtherThreads();
  return run;
}

bool sameWaypoints(const Waypoints& a, const Waypoints& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k) {
    if (!samePose(a[k], b[k])) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("roadmap at 1, 2 and all threads: identical graph, times and simplified paths",
          "[roadmap]") {
  // The serial run is the oracle of the threaded ones: bit-identical vertices, edges, durations,
  // reasons and waypoints. Every path is also re-checked densely against the changed world.
  struct Scenario {
    const char* name;
    AnalyticWorld world;
    Box block;
    RobotPose start;
    uint64_t seed;
  };
  const std::vector<Scenario> scenarios{
      {"ground box, rooms", roomsWorld(groundBox()), Box(Vec3(5.1, 1.8, 0), Vec3(5.7, 3.2, 2.0)),
       RobotPose(1.0, 1.0, 0.0, 0.3), 23},
      {"aerial box, wall and ceiling", aerialWorld(aerialBox()),
       Box(Vec3(7.0, 2.0, 0), Vec3(7.5, 8.0, 2.6)), RobotPose(1.0, 1.0, 1.0, 0.2), 29}};
  for (const Scenario& s : scenarios) {
    INFO(s.name);
    AnalyticWorld changed = s.world;
    changed.addBox(s.block.min(), s.block.max());
    const auto goals = sampleGoals(changed, 30, s.seed + 1, changed.space());
    const RoadmapRun one = runScenario(s.world, changed, s.block, s.start, goals, s.seed, 1);
    CHECK_FALSE(one.other_threads);  // 1 = the calling thread only
    CHECK(one.removed > 0);
    size_t reached = 0;
    for (size_t i = 0; i < goals.size(); ++i) {
      if (one.results[i].status != ReachStatus::kReached) continue;
      ++reached;
      CHECK(denseCollisionFree(changed, one.results[i].waypoints));
      CHECK(denseCollisionFree(changed, one.simplified[i]));
    }
    CHECK(reached >= goals.size() / 2);
    for (size_t threads : {size_t{2}, size_t{0}}) {
      INFO("threads " << threads);
      const RoadmapRun many =
          runScenario(s.world, changed, s.block, s.start, goals, s.seed, threads);
      if (threads == 2) CHECK(many.other_threads);
      CHECK(many.removed == one.removed);
      CHECK(many.vertices == one.vertices);
      CHECK(many.edges == one.edges);
      REQUIRE(many.results.size() == one.results.size());
      for (size_t i = 0; i < goals.size(); ++i) {
        INFO("goal " << i);
        CHECK(many.results[i].status == one.results[i].status);
        CHECK(many.results[i].reason == one.results[i].reason);
        // Bit-identical durations: == on doubles (inf == inf for the unreached).
        CHECK(many.results[i].duration_s == one.results[i].duration_s);
        CHECK(many.results[i].length_m == one.results[i].length_m);
        CHECK(sameWaypoints(many.results[i].waypoints, one.results[i].waypoints));
        CHECK(sameWaypoints(many.simplified[i], one.simplified[i]));
      }
    }
  }
}

TEST_CASE("RoadmapConfig num_threads: 0 means every core, 1 to 256 are valid", "[roadmap]") {
  RoadmapConfig c;
  c.bounds = Box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  for (size_t n : {size_t{0}, size_t{1}, size_t{2}, size_t{256}}) {
    c.num_threads = n;
    CHECK_NOTHROW(c.validate());
  }
  c.num_threads = 257;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("num_threads"));
}

TEST_CASE("simplify keeps paths valid and never slower", "[roadmap]") {
  const AnalyticWorld w = roomsWorld(groundCylinder());
  Roadmap rm(w.robot(), configFor(w, 13));
  rm.growStep(w);
  const RobotPose start(1.0, 1.0, 0.0, 0.3);
  const auto goals = sampleGoals(w, 25, 131, w.space());
  const auto res = rm.travelTimes(w, start, goals);
  double sum_before = 0.0, sum_after = 0.0;
  size_t n = 0, shorter = 0;
  for (size_t i = 0; i < goals.size(); ++i) {
    if (res[i].status != ReachStatus::kReached) continue;
    const Waypoints& in = res[i].waypoints;
    const Waypoints out = rm.simplify(w, in);
    CHECK(denseCollisionFree(w, out));
    const double d_in = csqmi::planning::pathDuration(w.robot(), in);
    const double d_out = csqmi::planning::pathDuration(w.robot(), out);
    CHECK(d_out <= d_in + 1e-12);
    CHECK(samePose(out.front(), in.front()));
    CHECK(samePose(out.back(), in.back()));
    const Waypoints again = rm.simplify(w, in);  // seeded: reproducible
    REQUIRE(again.size() == out.size());
    for (size_t k = 0; k < out.size(); ++k) CHECK(samePose(again[k], out[k]));
    sum_before += d_in;
    sum_after += d_out;
    shorter += d_out < d_in - 1e-9 ? 1 : 0;
    ++n;
  }
  std::printf("[roadmap] simplify: %zu paths, %zu faster, total duration %.1f s -> %.1f s\n", n,
              shorter, sum_before, sum_after);
  CHECK(n > 10);
  CHECK(shorter > 0);
  // An invalid input is returned unchanged.
  const Waypoints through_wall{RobotPose(4.0, 4.0, 0, 0), RobotPose(6.5, 4.0, 0, 0),
                               RobotPose(7.0, 6.0, 0, 0)};
  CHECK_FALSE(rm.pathValid(w, through_wall));
  const Waypoints same = rm.simplify(w, through_wall);
  REQUIRE(same.size() == through_wall.size());
}

TEST_CASE("the 1.3x rule holds in the rooms world for several seeds", "[roadmap]") {
  // Doors are the roadmap's hard case (narrow passages): every seed must pass, not just one.
  const AnalyticWorld w = roomsWorld(groundCylinder());
  const RobotPose start(1.0, 1.0, 0.0, 0.3);
  for (uint64_t seed : {101, 102, 103, 104, 105}) {
    Roadmap rm(w.robot(), configFor(w, seed));
    rm.growStep(w);
    const auto goals = sampleGoals(w, 60, 1000 + seed, w.space());
    const Comparison c = compare(w, rm.travelTimes(w, start, goals), start, goals);
    INFO("seed " << seed << " within " << c.fractionWithin());
    requireGood(c);
  }
}

TEST_CASE("grow samples mostly inside the focus regions and saturates", "[roadmap]") {
  const AnalyticWorld w = roomsWorld(groundCylinder());
  Roadmap rm(w.robot(), configFor(w, 29));
  const std::vector<Box> focus{Box(Vec3(11.5, 0.5, -1), Vec3(15.5, 4.5, 1))};
  const auto st = rm.grow(w, 300, &focus);
  const auto v = rm.vertexPositions();
  const size_t inside = std::count_if(v.begin(), v.end(), [&](const Vec3& p) {
    return p.x() >= 11.5 && p.x() <= 15.5 && p.y() >= 0.5 && p.y() <= 4.5;
  });
  std::printf(
      "[roadmap] focus: %zu of %zu vertices inside the 16 m2 focus box (focus_fraction "
      "0.8, the box is 8 %% of the bounds)\n",
      inside, v.size());
  CHECK(st.vertices_added == v.size());
  CHECK(static_cast<double>(inside) / v.size() > 0.7);
  // Repeated growth in the same 16 m2 saturates under the density cap (a sample is dropped when
  // 8 vertices are within 0.5 m; measured: about 18 vertices per m2 of free floor).
  auto insideCount = [&] {
    const auto vs = rm.vertexPositions();
    return static_cast<size_t>(std::count_if(vs.begin(), vs.end(), [&](const Vec3& p) {
      return p.x() >= 11.5 && p.x() <= 15.5 && p.y() >= 0.5 && p.y() <= 4.5;
    }));
  };
  std::vector<size_t> sizes;
  for (int step = 0; step < 25; ++step) {
    rm.grow(w, 300, &focus);
    sizes.push_back(insideCount());
  }
  std::printf(
      "[roadmap] saturation: vertices in the focus box after 2, 5, 10, 25 steps: %zu %zu "
      "%zu %zu\n",
      sizes[0], sizes[3], sizes[8], sizes[23]);
  CHECK(sizes[24] - sizes[19] <= sizes[24] / 50);  // the last five steps add <= 2 %
  CHECK(sizes[24] <= 20 * 16);
}

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

/// A state sampler with its own fixed-seed generator, so RRTConnect is reproducible.
class SeededSE2Sampler : public ob::StateSampler {
 public:
  SeededSE2Sampler(const ob::StateSpace* space, uint64_t seed)
      : ob::StateSampler(space), g_(seed) {}
  void sampleUniform(ob::State* s) override {
    const auto& b = space_->as<ob::SE2StateSpace>()->getBounds();
    auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    se2->setXY(u(b.low[0], b.high[0]), u(b.low[1], b.high[1]));
    se2->setYaw(u(-kPi, kPi));
  }
  void sampleUniformNear(ob::State* s, const ob::State* near, double d) override {
    const auto* n = near->as<ob::SE2StateSpace::StateType>();
    auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    se2->setXY(n->getX() + u(-d, d), n->getY() + u(-d, d));
    se2->setYaw(n->getYaw());
    space_->enforceBounds(s);
  }
  void sampleGaussian(ob::State* s, const ob::State* mean, double sd) override {
    sampleUniformNear(s, mean, sd);
  }

 private:
  double u(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(g_); }
  std::mt19937_64 g_;
};

class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, uint32_t seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(seed);
  }
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, uint32_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

/// Ground motion at the heading of travel (the body is a cylinder: turns cannot collide).
class WorldMotionValidator : public ob::MotionValidator {
 public:
  WorldMotionValidator(const ob::SpaceInformationPtr& si, const AnalyticWorld& w)
      : ob::MotionValidator(si), w_(w) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const auto* a = s1->as<ob::SE2StateSpace::StateType>();
    const auto* b = s2->as<ob::SE2StateSpace::StateType>();
    const double h = std::atan2(b->getY() - a->getY(), b->getX() - a->getX());
    return w_.isMotionValid(RobotPose(a->getX(), a->getY(), 0, h),
                            RobotPose(b->getX(), b->getY(), 0, h));
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last) const override {
    const bool ok = checkMotion(s1, s2);
    if (!ok) last.second = 0.0;
    return ok;
  }

 private:
  const AnalyticWorld& w_;
};

/// RRTConnect (seeded, iteration-limited) + OMPL simplification from start to goal; empty if
/// not solved.
Waypoints rrtConnectPath(const AnalyticWorld& w, const RobotPose& start, const RobotPose& goal,
                         uint32_t seed) {
  auto space = std::make_shared<ob::SE2StateSpace>();
  ob::RealVectorBounds b(2);
  b.setLow(0, w.space().min().x());
  b.setHigh(0, w.space().max().x());
  b.setLow(1, w.space().min().y());
  b.setHigh(1, w.space().max().y());
  space->setBounds(b);
  space->setSubspaceWeight(1, 0.0);  // heading follows travel: not part of the distance
  space->setStateSamplerAllocator(
      [seed](const ob::StateSpace* s) { return std::make_shared<SeededSE2Sampler>(s, seed); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&w](const ob::State* s) {
    const auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    return !w.collides(RobotPose(se2->getX(), se2->getY(), 0, se2->getYaw()));
  });
  si->setMotionValidator(std::make_shared<WorldMotionValidator>(si, w));
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<ob::SE2StateSpace> s(space), g(space);
  s->setXY(start.x, start.y);
  s->setYaw(start.yaw_rad);
  g->setXY(goal.x, goal.y);
  g->setYaw(goal.yaw_rad);
  pdef->setStartAndGoalStates(s, g);
  SeededRRTConnect planner(si, seed);
  planner.setRange(2.0);
  planner.setProblemDefinition(pdef);
  planner.setup();
  int iterations = 0;
  const ob::PlannerTerminationCondition ptc([&] { return ++iterations > 20000; });
  if (planner.solve(ptc) != ob::PlannerStatus::EXACT_SOLUTION) return {};
  auto path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  SeededSimplifier simp(si, seed + 1);
  for (int k = 0; k < 3; ++k) {
    simp.reduceVertices(path);
    simp.shortcutPath(path);
  }
  simp.collapseCloseVertices(path);
  Waypoints wp{start};
  for (size_t i = 1; i + 1 < path.getStateCount(); ++i) {
    const auto* st = path.getState(i)->as<ob::SE2StateSpace::StateType>();
    wp.emplace_back(st->getX(), st->getY(), 0.0, 0.0);
  }
  wp.push_back(goal);
  return wp;
}

}  // namespace

TEST_CASE("roadmap travel times vs single-query RRTConnect with simplification", "[roadmap]") {
  const AnalyticWorld w = roomsWorld(groundCylinder());
  Roadmap rm(w.robot(), configFor(w, 17));
  rm.growStep(w);
  const RobotPose start(1.0, 1.0, 0.0, 0.3);
  const std::vector<RobotPose> goals{RobotPose(8.0, 2.0, 0, 1.0), RobotPose(4.0, 10.0, 0, -1.0),
                                     RobotPose(14.0, 4.0, 0, 3.0), RobotPose(9.0, 10.5, 0, 0.0),
                                     RobotPose(13.0, 7.5, 0, -2.0)};
  const auto res = rm.travelTimes(w, start, goals);
  std::vector<double> ratios;
  for (size_t i = 0; i < goals.size(); ++i) {
    REQUIRE(res[i].status == ReachStatus::kReached);
    const Waypoints rrt = rrtConnectPath(w, start, goals[i], 100 + static_cast<uint32_t>(i));
    REQUIRE(rrt.size() >= 2);
    REQUIRE(denseCollisionFree(w, rrt));
    const double t_rrt = csqmi::planning::pathDuration(w.robot(), rrt);
    ratios.push_back(res[i].duration_s / t_rrt);
    // Stated factor: the roadmap's time is at most 1.3x the simplified single-query path's.
    CHECK(res[i].duration_s <= 1.3 * t_rrt);
  }
  std::printf("[roadmap] roadmap/RRTConnect+simplify duration ratios:");
  for (double r : ratios) std::printf(" %.3f", r);
  std::printf("\n");
}

TEST_CASE("roadmap warm step oracle budget", "[roadmap]") {
  // Cost proxy independent of the machine: isValid equivalents (one per isValid, one per 5 cm or
  // 5 deg of motion, i.e. a checker at half-voxel steps of a 0.1 m map).
  const AnalyticWorld w = roomsWorld(groundCylinder());
  Roadmap rm(w.robot(), configFor(w, 19));
  w.resetCounters();
  const auto cold = rm.growStep(w);
  const double cold_equiv = w.equivalents();
  const RobotPose start(1.0, 1.0, 0.0, 0.3);
  const auto goals = sampleGoals(w, 80, 191, w.space());
  w.resetCounters();
  const auto warm = rm.growStep(w);
  const double grow_equiv = w.equivalents();
  w.resetCounters();
  const auto res = rm.travelTimes(w, start, goals);
  const double tt_equiv = w.equivalents();
  std::printf(
      "[roadmap] budget: cold grow %zu samples -> %zu vertices, %zu edge checks, %.0f equiv; warm "
      "grow %zu samples -> %zu vertices, %zu edge checks, %.0f equiv; travelTimes(80) %.0f equiv\n",
      cold.samples, cold.vertices_added, cold.edges_checked, cold_equiv, warm.samples,
      warm.vertices_added, warm.edges_checked, grow_equiv, tt_equiv);
  // 60 k equivalents = 240 ms at 4 us each on one core.
  CHECK(grow_equiv + tt_equiv < 60000.0);
  CHECK(res.size() == goals.size());
}

TEST_CASE("roadmap seed sweep", "[.][roadmap-sweep]") {
  // Hidden (run with "[roadmap-sweep]"): the 1.3x rule over many seeds. SWEEP_WORLD 0 rooms,
  // 1 maze, 2 pillars, 3 aerial; SWEEP_SEEDS seeds; RM_UC overrides useful_cycle_attempts.
  auto envd = [](const char* n, double d) {
    const char* v = std::getenv(n);
    return v ? std::atof(v) : d;
  };
  const int seeds = static_cast<int>(envd("SWEEP_SEEDS", 10));
  const int world = static_cast<int>(envd("SWEEP_WORLD", 0));
  double worst = 1.0, sum = 0.0, max_ratio = 0.0, equiv = 0.0;
  int below = 0;
  for (int s = 1; s <= seeds; ++s) {
    AnalyticWorld w = world == 0   ? roomsWorld(groundCylinder())
                      : world == 1 ? mazeWorld(groundCylinder(), 3)
                      : world == 2 ? pillarWorld(groundCylinder(), 5)
                                   : aerialWorld(aerialSphere());
    RoadmapConfig cfg = configFor(w, 1000 + s);
    cfg.useful_cycle_attempts = static_cast<size_t>(envd("RM_UC", cfg.useful_cycle_attempts));
    Roadmap rm(w.robot(), cfg);
    w.resetCounters();
    rm.growStep(w);
    equiv += w.equivalents();
    const RobotPose start = world == 3   ? RobotPose(1.0, 1.0, 1.0, 0.0)
                            : world == 1 ? RobotPose(0.85, 0.85, 0.0, 1.0)
                                         : RobotPose(1.0, 1.0, 0.0, 0.3);
    const auto goals = sampleGoals(w, 80, 5000 + s, w.space());
    const auto res = rm.travelTimes(w, start, goals);
    const Comparison c = compare(w, res, start, goals);
    CHECK(c.invalid_paths == 0);
    CHECK(c.false_reached == 0);
    worst = std::min(worst, c.fractionWithin());
    sum += c.fractionWithin();
    max_ratio = std::max(max_ratio, c.max());
    below += c.fractionWithin() < 0.95 ? 1 : 0;
  }
  std::printf(
      "[roadmap-sweep] world %d, %d seeds: within 1.3x worst %.3f mean %.3f, seeds below 0.95: "
      "%d, max ratio %.3f, cold-step oracle equivalents mean %.0f\n",
      world, seeds, worst, sum / seeds, below, max_ratio, equiv / seeds);
}
