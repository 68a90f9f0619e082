#pragma once
/// @file How one travel-time query attaches its start and goals to the roadmap's graph. The start
/// is connected to its connection_candidates nearest vertices within goal_connection_radius_m
/// (all checked). A goal is connected lazily: the ways to finish at it (through one of its nearest
/// vertices, or the direct start -> goal motion) are ranked by their exact arrival time and their
/// motions are checked in that order until one is valid. For an aerial box the yaw sweep of a
/// segment depends on the incoming direction, so each transition of a chosen path is checked and
/// the search repeated without the failing ones (transition rounds). Private to
/// modules/planning/src.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "csqmi/planning/roadmap.hpp"
#include "roadmap_context.hpp"
#include "roadmap_graph.hpp"
#include "roadmap_search.hpp"

namespace csqmi::planning::roadmap_detail {

/// Rounds of search + transition checks for bodies whose yaw sweep depends on the incoming edge.
inline constexpr int kMaxTransitionRounds = 8;

/// A way to finish at a goal: the last search state (an arc or a start arc) and the total time.
struct Option {
  double cost_s;
  uint32_t state;     ///< kNone: the direct start -> goal motion
  uint32_t vertex;    ///< the vertex the last segment leaves (kNone for the direct motion)
  uint32_t rank = 0;  ///< the vertex's rank among the goal's nearest (0 for the direct motion)
};

/// The per-query state of the start and goal connections. Lives for one travelTimes() call; the
/// graph is not changed.
class GoalConnection {
 public:
  /// All references must outlive it.
  GoalConnection(const RoadmapContext& ctx, const RoadmapGraph& graph, const ValidityOracle& oracle,
                 const RobotPose& start, const std::vector<RobotPose>& goals);

  /// Start arcs: the start's connection_candidates nearest vertices within the radius, all
  /// checked (the turn from the start heading is part of the motion).
  void connectStart();
  /// Goal validity (finite, at the ground z, collision-free; invalid goals get their status and
  /// reason in `out`) and each valid goal's candidate vertices: its connection_candidates nearest
  /// within the radius.
  void findGoalCandidates(std::vector<TravelResult>& out);
  /// The states the search must settle (the in-states of every candidate vertex) and their count.
  [[nodiscard]] std::vector<char> neededStates(size_t& count) const;
  /// Per valid goal, its options ranked by total time (ties by vertex, then state); also records
  /// why the goal would not be reached.
  [[nodiscard]] std::vector<std::vector<Option>> rankOptions(const SearchResult& search);
  /// Checks each goal's options lazily, cheapest first, until one is valid (goals in parallel).
  void lazyChecks(const std::vector<std::vector<Option>>& options);
  /// True when the search must be checked transition by transition (aerial box body).
  [[nodiscard]] bool checksTransitions() const { return check_transitions_; }
  /// Checks every transition of the chosen paths with its real yaw sweep and bans the blocked
  /// ones; true when a new one was banned (the search is then repeated).
  bool banBlockedTransitions(const SearchResult& search);
  /// Out of rounds: goals whose path still has a blocked transition are not reached.
  void dropBlockedPaths(const SearchResult& search);

  /// The start's checked motions (after connectStart()).
  [[nodiscard]] const std::vector<StartArc>& startArcs() const { return sa_; }
  /// The search states of this query (the graph's arcs, then the start arcs).
  [[nodiscard]] SearchStates states() const { return SearchStates(graph_, sa_); }
  /// Transitions found blocked so far (transitionKey(from, to)).
  [[nodiscard]] const std::unordered_set<uint64_t>& banned() const { return banned_; }
  /// Goal g passed its validity checks.
  [[nodiscard]] bool goalOk(size_t g) const { return goal_ok_[g] != 0; }
  /// Goal g has a valid connection (after lazyChecks()).
  [[nodiscard]] bool hasChoice(size_t g) const { return has_choice_[g] != 0; }
  /// Goal g's valid connection (when hasChoice(g)).
  [[nodiscard]] const Option& chosen(size_t g) const { return chosen_[g]; }
  /// Why goal g is not reached (when it is not).
  [[nodiscard]] const std::string& why(size_t g) const { return why_[g]; }

 private:
  /// The connection_candidates nearest vertices within goal_connection_radius_m of `p`, nearest
  /// first, without those straight above or below it (no heading defined).
  [[nodiscard]] std::vector<uint32_t> nearVertices(const Eigen::Vector3d& p) const;
  /// In-states of a vertex: the reverse of its out-arcs, and the start arcs ending there.
  void inStates(uint32_t v, std::vector<uint32_t>& in) const;
  /// Appends goal g's options through its rank-th candidate vertex; false when no in-state of the
  /// vertex was reached.
  bool vertexOptions(size_t g, size_t rank, const SearchResult& search, std::vector<uint32_t>& in,
                     std::vector<Option>& opts) const;
  /// The reason goal g is not reached, given how many of its candidates the search reached.
  [[nodiscard]] std::string unreachedReason(size_t g, size_t reached_candidates) const;
  /// Goal g's lazy checks (touches only goal g's slots).
  void lazyCheck(size_t g, const std::vector<Option>& options);
  /// The motion of option `o` to goal g and its final turn, cached per goal.
  bool connectionValid(size_t g, const Option& o);
  /// The motion from state p into state s with the heading of p (cached).
  bool transitionValid(uint32_t p, uint32_t s);

  const RoadmapContext& ctx_;
  const RoadmapGraph& graph_;
  const ValidityOracle& oracle_;
  const RobotPose& start_;
  const std::vector<RobotPose>& goals_;
  Eigen::Vector3d ps_;  // start position
  bool check_transitions_;

  std::vector<StartArc> sa_;
  std::unordered_map<uint32_t, std::vector<uint32_t>> start_in_;  // start-arc states per vertex
  std::vector<std::vector<uint32_t>> gcand_;                      // candidate vertices per goal
  std::vector<char> goal_ok_;
  // Motion checks of goal connections made in this query, per goal, keyed by (state, vertex);
  // transition checks (aerial box) keyed by (state, next state).
  std::vector<std::unordered_map<uint64_t, char>> goal_motion_cache_;
  std::unordered_map<uint64_t, char> transition_cache_;
  std::unordered_set<uint64_t> banned_;
  std::vector<Option> chosen_;
  std::vector<char> has_choice_;
  std::vector<std::string> why_;
};

}  // namespace csqmi::planning::roadmap_detail
