#pragma once
/// @file The roadmap's graph search: one Dijkstra over (vertex, incoming direction) states, i.e.
/// over the directed edges (the line graph), which counts the turn-in-place time of a ground robot
/// and the yaw time of an aerial robot exactly as segmentDuration() / pathDuration() define them;
/// and the assembly of Roadmap::travelTimes() from it and the goal connection (roadmap_goals.hpp).
/// Private to modules/planning/src.
#include <cstddef>
#include <cstdint>
#include <unordered_set>
#include <vector>

#include "csqmi/planning/roadmap.hpp"
#include "roadmap_context.hpp"
#include "roadmap_graph.hpp"

namespace csqmi::planning::roadmap_detail {

/// A checked motion from the start pose to a vertex: a search state of its own.
struct StartArc {
  uint32_t target;  ///< the vertex reached
  double heading;   ///< heading of travel (the yaw on arrival)
  double cost_s;    ///< segmentDuration from the start pose, its turn included
};

/// The states of the search: the graph's arcs (0 .. numArcs() - 1), then the start arcs. A state
/// is the robot at its target vertex, arrived at its heading.
class SearchStates {
 public:
  /// Both must outlive it.
  SearchStates(const RoadmapGraph& graph, const std::vector<StartArc>& start_arcs)
      : csr_(graph.csr()), sa_(start_arcs), na_(graph.numArcs()) {}
  /// Number of arc states (the first start-arc state's index).
  [[nodiscard]] uint32_t numArcs() const { return na_; }
  /// Number of states.
  [[nodiscard]] size_t size() const { return na_ + sa_.size(); }
  /// The vertex a state stands at.
  [[nodiscard]] uint32_t target(uint32_t s) const {
    return s < na_ ? csr_.target[s] : sa_[s - na_].target;
  }
  /// The heading a state arrived with.
  [[nodiscard]] double heading(uint32_t s) const {
    return s < na_ ? csr_.heading[s] : sa_[s - na_].heading;
  }

 private:
  const RoadmapGraph::Csr& csr_;
  const std::vector<StartArc>& sa_;
  uint32_t na_;
};

/// Key of the transition from search state `from` to state `to` (banned and cached transitions).
inline uint64_t transitionKey(uint32_t from, uint32_t to) {
  return (static_cast<uint64_t>(from) << 32) | to;
}

/// Arrival times of the search states and the state each was reached from (kNone: a start arc,
/// or not reached).
struct SearchResult {
  std::vector<double> dist;
  std::vector<uint32_t> parent;
};

/// Dijkstra over the directed edges from the start arcs; stops once every state flagged in
/// `needed` (`needed_count` of them) is settled, and never takes a transition in `banned`
/// (transitionKey(state, arc)).
[[nodiscard]] SearchResult lineGraphDijkstra(const RoadmapContext& ctx, const RoadmapGraph& graph,
                                             const std::vector<StartArc>& start_arcs,
                                             std::vector<char> needed, size_t needed_count,
                                             const std::unordered_set<uint64_t>& banned);

/// Roadmap::travelTimes(): the start and the goals attached to the graph for this query only
/// (roadmap_goals.hpp), one search, and a path per reached goal.
[[nodiscard]] std::vector<TravelResult> travelTimes(const RoadmapContext& ctx,
                                                    const RoadmapGraph& graph,
                                                    const ValidityOracle& oracle,
                                                    const RobotPose& start,
                                                    const std::vector<RobotPose>& goals);

}  // namespace csqmi::planning::roadmap_detail
