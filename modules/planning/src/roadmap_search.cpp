#include "roadmap_search.hpp"

#include <cmath>
#include <functional>
#include <queue>
#include <string>
#include <utility>

#include "csqmi/core/error.hpp"
#include "roadmap_common.hpp"
#include "roadmap_goals.hpp"

namespace csqmi::planning::roadmap_detail {

namespace {

/// One step of the line-graph search: from heading `h_in` at an arc's source along the arc.
/// segmentDuration's formula (robot.cpp) with headingDiff for angleDiff, so sums equal
/// pathDuration up to rounding (tested to 1e-9). The motion model comes as values, not through
/// the context: the search's writes to its distance array could otherwise alias them, and they
/// would be reloaded on every step.
struct StepCost {
  bool ground;
  double yaw_rate_radps;
  const RoadmapGraph::Csr& csr;
  [[nodiscard]] double operator()(double h_in, uint32_t arc) const {
    const double turn_s = std::abs(headingDiff(h_in, csr.heading[arc])) / yaw_rate_radps;
    if (ground) return turn_s + csr.drive_s[arc];
    return std::max(csr.drive_s[arc], turn_s);
  }
};

}  // namespace

SearchResult lineGraphDijkstra(const RoadmapContext& ctx, const RoadmapGraph& graph,
                               const std::vector<StartArc>& start_arcs, std::vector<char> needed,
                               size_t needed_count, const std::unordered_set<uint64_t>& banned) {
  const SearchStates states(graph, start_arcs);
  const RoadmapGraph::Csr& csr = graph.csr();
  const uint32_t na = states.numArcs();
  const size_t ns = states.size();
  SearchResult s;
  s.dist.assign(ns, kInf);
  s.parent.assign(ns, kNone);
  using Item = std::pair<double, uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  for (size_t k = 0; k < start_arcs.size(); ++k) {
    const auto st = static_cast<uint32_t>(na + k);
    s.dist[st] = start_arcs[k].cost_s;
    heap.emplace(start_arcs[k].cost_s, st);
  }
  if (needed_count == 0) return s;  // no goal needs the graph
  std::vector<char> settled(ns, 0);
  // Dominance: a state reaching v more than a half turn's time after v's first settled state
  // cannot improve any successor (from the first one the robot turns to any heading in at most
  // pi / yaw_rate), so its arcs are not relaxed. Exact for both motion models; not used with
  // banned transitions (the first state may lack a transition the later one has).
  std::vector<double> first_at(graph.vertices().size(), kInf);
  const double half_turn_s = kPi / ctx.robot.limits.yaw_rate_radps;
  const StepCost step_cost{ctx.ground(), ctx.robot.limits.yaw_rate_radps, csr};
  const bool dominance = banned.empty();
  while (!heap.empty()) {
    const auto [d, st] = heap.top();
    heap.pop();
    if (settled[st] || d > s.dist[st]) continue;
    settled[st] = 1;
    if (needed[st]) {
      needed[st] = 0;
      if (--needed_count == 0) break;
    }
    const uint32_t v = states.target(st);
    if (dominance) {
      if (d > first_at[v] + half_turn_s) continue;
      if (first_at[v] == kInf) first_at[v] = d;
    }
    const double h_in = states.heading(st);
    for (uint32_t j = csr.first[v]; j < csr.first[v + 1]; ++j) {
      // (U-turns along the same edge are relaxed too: never optimal, but excluding them would
      // break the dominance argument above.)
      if (!dominance && banned.count(transitionKey(st, j))) continue;
      const double nd = d + step_cost(h_in, j);
      if (nd < s.dist[j]) {
        s.dist[j] = nd;
        s.parent[j] = st;
        heap.emplace(nd, j);
      }
    }
  }
  return s;
}

namespace {

/// Every result gets `status` and `why` (the start itself is the problem).
std::vector<TravelResult> failAll(size_t n, ReachStatus status, const std::string& why) {
  std::vector<TravelResult> out(n);
  for (auto& r : out) {
    r.status = status;
    r.reason = why;
  }
  return out;
}

/// The path of a reached goal: the start pose, the vertices of the chosen search states (yaw =
/// heading of arrival), the goal pose.
TravelResult reachedResult(const RoadmapGraph& graph, const GoalConnection& gc,
                           const SearchResult& search, const RobotPose& start,
                           const RobotPose& goal, const Option& o) {
  const SearchStates states = gc.states();
  std::vector<uint32_t> chain;
  if (o.state != kNone) {
    for (uint32_t s = o.state; s != kNone; s = search.parent[s]) chain.push_back(s);
  }
  Waypoints wp;
  wp.reserve(chain.size() + 2);
  wp.push_back(start);
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    wp.push_back(poseAt(graph.position(states.target(*it)), states.heading(*it)));
  }
  wp.push_back(goal);
  TravelResult r;
  r.status = ReachStatus::kReached;
  r.duration_s = o.cost_s;
  r.length_m = pathLength(wp);
  r.waypoints = std::move(wp);
  return r;
}

/// One search, then the goal connections checked, repeated while transitions get banned.
SearchResult searchAndConnect(const RoadmapContext& ctx, const RoadmapGraph& graph,
                              GoalConnection& gc) {
  size_t needed_count = 0;
  const std::vector<char> needed = gc.neededStates(needed_count);
  SearchResult search;
  for (int round = 0;; ++round) {
    search = lineGraphDijkstra(ctx, graph, gc.startArcs(), needed, needed_count, gc.banned());
    gc.lazyChecks(gc.rankOptions(search));
    if (!gc.checksTransitions() || !gc.banBlockedTransitions(search)) break;
    if (round + 1 == kMaxTransitionRounds) {
      gc.dropBlockedPaths(search);
      break;
    }
  }
  return search;
}

}  // namespace

std::vector<TravelResult> travelTimes(const RoadmapContext& ctx, const RoadmapGraph& graph,
                                      const ValidityOracle& oracle, const RobotPose& start,
                                      const std::vector<RobotPose>& goals) {
  if (!start.isFinite()) throw InvalidArgument("Roadmap::travelTimes: start pose is not finite");
  if (ctx.ground() && std::abs(start.z - ctx.cfg.ground_z_m) > kGroundZTolerance_m) {
    return failAll(goals.size(), ReachStatus::kStartInvalid,
                   "start z " + std::to_string(start.z) + " differs from the roadmap's ground z " +
                       std::to_string(ctx.cfg.ground_z_m));
  }
  if (!oracle.isValid(start)) {
    return failAll(goals.size(), ReachStatus::kStartInvalid, "start pose collides");
  }
  std::vector<TravelResult> out(goals.size());
  GoalConnection gc(ctx, graph, oracle, start, goals);
  gc.connectStart();
  gc.findGoalCandidates(out);
  const SearchResult search = searchAndConnect(ctx, graph, gc);
  for (size_t g = 0; g < goals.size(); ++g) {
    if (!gc.goalOk(g)) continue;
    if (!gc.hasChoice(g)) {
      out[g].status = ReachStatus::kNoConnection;
      out[g].reason = gc.why(g);
      continue;
    }
    out[g] = reachedResult(graph, gc, search, start, goals[g], gc.chosen(g));
  }
  return out;
}

}  // namespace csqmi::planning::roadmap_detail
