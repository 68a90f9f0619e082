#pragma once
/// @file A persistent probabilistic roadmap that gives travel times from one start to every goal
/// of a planning step with one graph search, and is kept, grown and re-validated across steps
/// (issue 6 item 6).
///
/// Why not OMPL's PRM: `PRM::addMilestone` is protected, with `GoalStates` it returns the first
/// goal it connects rather than the cheapest, it grows on wall time (no fixed-seed reproducibility)
/// and cannot drop vertices or edges where the map changed (OMPL 1.5.2).
/// The graph here is ours; OMPL provides the state spaces, the nearest-neighbour structure (GNAT)
/// and the path simplifier.
///
/// Graph. Vertices are robot base positions: ground (x, y) at the fixed base height
/// `RoadmapConfig::ground_z_m`; aerial (x, y, z) within the sampling bounds and the robot's
/// altitude bounds. Headings follow the direction of travel (robot.hpp's motion model), so a vertex
/// carries no yaw: a vertex is valid at every heading its edges may use. For a rotation-invariant
/// body (cylinder, sphere) one isValid() suffices; for a box the body must be valid at every yaw
/// (sampled every `yaw_check_step_rad`), because the robot turns in place at a vertex (ground) or
/// yaws while it leaves it (aerial). An edge is a straight motion checked with isMotionValid() at
/// its heading of travel. The body is symmetric under a half turn (a centred box, cylinder or
/// sphere), so one check serves both directions of an edge. Each new vertex is joined to its
/// `k_neighbors` nearest vertices, plus a few "useful cycle" edges (Nieuwenhuisen and Overmars,
/// ICRA 2004): vertices nearby whose graph distance is much longer than the straight line. k
/// nearest neighbours alone often fail to straddle a door (measured on the three-room test world:
/// without these edges 3 of 20 seeds failed the 1.3x rule, worst 76 % of goals within 1.3x of a
/// grid search; with two per vertex none of 20, worst 98.8 %, for 7 % more oracle work). A density
/// cap stops growth where the graph is already dense, so repeated steps do not grow the graph
/// search without bound.
///
/// Travel times. One Dijkstra over (vertex, incoming direction) states, i.e. over the directed
/// edges (the line graph), counts the turn-in-place time of a ground robot and the yaw time of an
/// aerial robot exactly as segmentDuration() / pathDuration() define them: from the start pose (its
/// yaw) to each goal pose (its final yaw). The start and the goals are attached to the graph for
/// the query only; the persistent graph never changes in a query (travelTimes() is const and
/// re-entrant). The start is connected to its `connection_candidates` nearest vertices within
/// `goal_connection_radius_m` (all checked); a goal is connected lazily: its nearest vertices are
/// ranked by the exact arrival time through each of them and motions are checked in that order
/// until one is valid (typically one or two motion checks per goal; the `k_neighbors` nearest are
/// always tried, farther ones until `goal_connection_checks` failed), and the direct start -> goal
/// motion is tried when it would be the fastest. For an aerial box the yaw sweep of a segment
/// depends on the incoming direction, so each transition of a chosen path is checked and the search
/// repeated without the failing ones.
///
/// Determinism. Samples come from the Roadmap's own std::mt19937_64 seeded from `seed` (never
/// OMPL's global RNG), growth stops on sample counts (never on wall time), validity checks may run
/// on several threads but their results are applied in a fixed order, and the simplifier uses a
/// seeded generator: the same seed and the same oracle give the same graph, the same times and the
/// same simplified paths.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "csqmi/planning/robot.hpp"

namespace csqmi::planning {

/// Budgets and geometry of a Roadmap. Defaults are the planner's (issue 6 item 6).
struct RoadmapConfig {
  size_t initial_samples = 1500;          ///< Samples of the first growStep().
  size_t samples_per_step = 300;          ///< Samples of each later growStep().
  size_t k_neighbors = 15;                ///< Edges tried per new vertex (its nearest neighbours).
  double max_edge_length_m = 3.0;         ///< Longest edge tried.
  double goal_connection_radius_m = 3.0;  ///< Start/goal attach to vertices within this distance.
  /// A start or goal considers its this many nearest vertices within goal_connection_radius_m
  /// (the start's are all checked; a goal's lazily, fastest arrival first).
  size_t connection_candidates = 50;
  /// A goal tries its k_neighbors nearest vertices, and beyond those at most this many invalid
  /// connection motions.
  size_t goal_connection_checks = 5;
  uint64_t seed = 1;  ///< Seed of the sampling generator.
  /// Sampling bounds of the base positions (world). Ground: x, y only (z is ground_z_m); aerial:
  /// intersected with the robot's altitude bounds.
  Eigen::AlignedBox3d bounds;
  /// Ground robots: the base z of every vertex (the start's z). Must be finite for a ground robot;
  /// ignored for an aerial one. Starts and goals must lie at this z (within 1 mm).
  double ground_z_m = std::numeric_limits<double>::quiet_NaN();
  /// A sample closer than this to an existing vertex is dropped (no near-duplicate vertices).
  double min_vertex_separation_m = 0.05;
  /// A sample with max_vertices_in_radius vertices within density_radius_m already is dropped, so
  /// repeated growth in the same place saturates instead of growing the graph (and the graph
  /// search) without bound: with the defaults at about 18 vertices per m2 of free floor (measured;
  /// the first 1500-sample step of a 190 m2 world gives ~6 per m2). 0 disables the cap.
  size_t max_vertices_in_radius = 8;
  double density_radius_m = 0.5;
  /// Useful cycles: each new vertex also tries this many vertices within useful_cycle_radius_m
  /// whose graph distance exceeds useful_cycle_stretch times the straight line (narrow passages,
  /// doors).
  size_t useful_cycle_attempts = 2;
  double useful_cycle_stretch = 1.5;
  double useful_cycle_radius_m = 2.0;  ///< Candidates within this (and max_edge_length_m).
  /// Fraction of a grow() call's samples drawn inside the focus regions when they are given.
  double focus_fraction = 0.8;
  /// Yaw step of the turn-in-place checks of a box body (vertices, goal headings).
  double yaw_check_step_rad = 0.1;
  /// Threads for the validity checks, from OpenMP's pool (no threads are started per call):
  /// 0 = every core the process may use (omp_get_max_threads()), N = N threads, 1 = the calling
  /// thread only. With more than one the oracle is called from several threads, as ValidityOracle
  /// allows. Results do not depend on it. 0..256.
  size_t num_threads = 1;
  /// Throws InvalidArgument naming every bad field.
  void validate() const;
};

enum class ReachStatus { kReached, kGoalInvalid, kNoConnection, kStartInvalid };
[[nodiscard]] const char* toString(ReachStatus s);

/// Travel from the start to one goal.
struct TravelResult {
  ReachStatus status = ReachStatus::kNoConnection;
  /// Duration under the motion model (== pathDuration(robot, waypoints)); +inf unless reached.
  double duration_s = std::numeric_limits<double>::infinity();
  double length_m = std::numeric_limits<double>::infinity();  ///< pathLength(waypoints).
  /// Start pose (its yaw), the roadmap vertices (yaw = heading of arrival), the goal pose (its
  /// yaw).
  Waypoints waypoints;
  std::string reason;  ///< Why it is not reached (empty when reached).
};

/// What one grow() did.
struct GrowStats {
  size_t samples = 0;    ///< Positions drawn.
  size_t too_close = 0;  ///< Dropped: too close to a vertex or crowded.
  size_t invalid = 0;    ///< Rejected by the oracle.
  size_t vertices_added = 0;
  size_t edges_checked = 0;  ///< isMotionValid() calls.
  size_t edges_added = 0;
};

/// The persistent roadmap. Not copyable; movable. Const members are safe to call concurrently;
/// grow() and invalidate() must not run concurrently with anything else on the same object.
class Roadmap {
 public:
  /// Validates the robot and the config (InvalidArgument naming the field).
  Roadmap(const RobotModel& robot, RoadmapConfig config);
  ~Roadmap();
  Roadmap(Roadmap&&) noexcept;
  Roadmap& operator=(Roadmap&&) noexcept;
  Roadmap(const Roadmap&) = delete;
  Roadmap& operator=(const Roadmap&) = delete;

  /// Draws `samples` positions (a fraction focus_fraction of them inside `focus` when given and
  /// non-empty, the rest in the bounds), keeps the valid ones that are not too close to a vertex
  /// and connects each to its k_neighbors nearest vertices (old and new) within max_edge_length_m
  /// where the motion is valid.
  GrowStats grow(const ValidityOracle& oracle, size_t samples,
                 const std::vector<Eigen::AlignedBox3d>* focus = nullptr);
  /// grow() with initial_samples on the first call and samples_per_step afterwards.
  GrowStats growStep(const ValidityOracle& oracle,
                     const std::vector<Eigen::AlignedBox3d>* focus = nullptr);

  /// Re-validates the vertices and edges whose body-inflated AABB intersects one of `changed` (the
  /// map changed there) and removes the invalid ones; returns how many vertices plus edges were
  /// removed. Only regions where space became less free (cells turned occupied, or free cells
  /// turned unknown when unknown counts as obstacle) need to be passed: where space only became
  /// freer nothing valid turns invalid; grow() with those regions as focus adds the new space.
  size_t invalidate(const ValidityOracle& oracle, const std::vector<Eigen::AlignedBox3d>& changed);

  /// Travel times from `start` to every goal (one result per goal, in order) with one graph search.
  [[nodiscard]] std::vector<TravelResult> travelTimes(const ValidityOracle& oracle,
                                                      const RobotPose& start,
                                                      const std::vector<RobotPose>& goals) const;

  /// OMPL PathSimplifier (reduce vertices + shortcut, seeded) on one path, then a greedy pass that
  /// drops waypoints while the duration (turns included) falls; returns a path that is valid under
  /// `oracle` (checked with pathValid()), has the same first and last pose and is never longer in
  /// duration than the input. When the input itself is not valid it is returned unchanged.
  [[nodiscard]] Waypoints simplify(const ValidityOracle& oracle, const Waypoints& path) const;

  /// The exact check of a waypoint path under the motion model: every segment with the heading the
  /// robot has when it starts it (ground: the turn in place is part of isMotionValid; aerial: the
  /// yaw sweep from the incoming heading), the final turn to the last waypoint's yaw, and the start
  /// pose. False for an empty path or a non-finite waypoint.
  [[nodiscard]] bool pathValid(const ValidityOracle& oracle, const Waypoints& path) const;

  [[nodiscard]] size_t numVertices() const;
  [[nodiscard]] size_t numEdges() const;
  /// Positions of the live vertices (ascending vertex id).
  [[nodiscard]] std::vector<Eigen::Vector3d> vertexPositions() const;
  /// The live edges as their end positions (for drawing and for tests).
  [[nodiscard]] std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> edgeSegments() const;
  [[nodiscard]] const RobotModel& robot() const;
  [[nodiscard]] const RoadmapConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace csqmi::planning
