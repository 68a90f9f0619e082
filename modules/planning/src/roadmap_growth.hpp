#pragma once
/// @file Growth and repair of the roadmap's graph: sampling (with focus regions), the crowding
/// rule, edges to the k nearest neighbours, useful cycles (Nieuwenhuisen and Overmars, ICRA 2004)
/// and the re-validation of what a map change touched. Private to modules/planning/src.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "csqmi/planning/roadmap.hpp"
#include "roadmap_context.hpp"
#include "roadmap_graph.hpp"

namespace csqmi::planning::roadmap_detail {

/// Grows and repairs one graph. Samples come from its own std::mt19937_64 seeded from
/// RoadmapConfig::seed; oracle calls may run on several threads, their results are applied in a
/// fixed order, so the same seed and the same oracle give the same graph at any thread count.
class RoadmapGrowth {
 public:
  /// `ctx` and `graph` must outlive it.
  RoadmapGrowth(const RoadmapContext& ctx, RoadmapGraph& graph);

  /// Roadmap::grow(): draws `samples` positions, adds the valid uncrowded ones and their edges.
  GrowStats grow(const ValidityOracle& oracle, size_t samples,
                 const std::vector<Eigen::AlignedBox3d>* focus);
  /// Roadmap::invalidate(): re-checks what `changed` touches; returns vertices + edges removed.
  size_t invalidate(const ValidityOracle& oracle, const std::vector<Eigen::AlignedBox3d>& changed);
  /// True once grow() has run (growStep() then uses samples_per_step).
  [[nodiscard]] bool grownOnce() const { return grown_once_; }

 private:
  using Pair = std::pair<uint32_t, uint32_t>;  // (min id, max id)
  /// Focus boxes clipped to the sampling box and their cumulative weights.
  struct Focus {
    std::vector<Eigen::AlignedBox3d> boxes;
    std::vector<double> cumulative;
  };

  double u01();
  Eigen::Vector3d drawIn(const Eigen::AlignedBox3d& box);
  [[nodiscard]] Focus focusBoxes(const std::vector<Eigen::AlignedBox3d>* focus) const;
  std::vector<Eigen::Vector3d> drawSamples(size_t samples, const Focus& focus);
  /// Too close to a vertex, or max_vertices_in_radius vertices already within density_radius_m.
  [[nodiscard]] bool crowded(const Eigen::Vector3d& p) const;
  /// Checks the samples and adds the valid uncrowded ones in sample order; returns their ids.
  std::vector<uint32_t> addVertices(const ValidityOracle& oracle,
                                    const std::vector<Eigen::Vector3d>& cand, GrowStats& st);
  /// Each new vertex with its k_neighbors nearest (old and new) within max_edge_length_m, sorted
  /// and unique.
  [[nodiscard]] std::vector<Pair> nearestPairs(const std::vector<uint32_t>& added) const;
  /// The motion checks of `pairs` (possibly on several threads), one flag per pair.
  [[nodiscard]] std::vector<char> checkEdges(const ValidityOracle& oracle,
                                             const std::vector<Pair>& pairs) const;
  /// Useful-cycle edges of the new vertices, in chunks (step 8 of grow()).
  void addUsefulCycles(const ValidityOracle& oracle, const std::vector<uint32_t>& added,
                       GrowStats& st);
  /// Appends (min, max) pairs: up to useful_cycle_attempts vertices within useful_cycle_radius_m
  /// of v, not adjacent to it, whose graph distance from v exceeds useful_cycle_stretch times the
  /// straight distance; drawn at random (from the roadmap's generator) among those.
  void usefulCycleCandidates(uint32_t v, std::vector<Pair>& out);
  /// Graph distances from v (edge lengths) up to `bound` into local_dist_; returns the vertices
  /// it set (to be reset to +inf by the caller).
  std::vector<uint32_t> boundedDistances(uint32_t v, double bound);

  const RoadmapContext& ctx_;
  RoadmapGraph& graph_;
  std::mt19937_64 rng_;
  bool grown_once_ = false;
  std::vector<double> local_dist_;  // scratch of usefulCycleCandidates, +inf between calls
  std::vector<std::pair<double, uint32_t>> local_heap_;
};

}  // namespace csqmi::planning::roadmap_detail
