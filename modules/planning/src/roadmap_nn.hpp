#pragma once
/// @file The nearest-neighbour index of the roadmap's vertex positions: a plain C++ front of
/// OMPL's GNAT (ompl::NearestNeighborsGNAT), implemented in roadmap_ompl.cpp so that a single
/// translation unit of the roadmap includes OMPL headers. Private to modules/planning/src.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "roadmap_common.hpp"

namespace csqmi::planning::roadmap_detail {

/// Vertex positions by id, Euclidean distance in 3D. Queries are safe to call concurrently (they
/// take a lock: GNAT's queries bump a mutable counter); add() and remove() are not.
class VertexIndex {
 public:
  VertexIndex();
  ~VertexIndex();
  VertexIndex(const VertexIndex&) = delete;
  VertexIndex& operator=(const VertexIndex&) = delete;

  /// Adds vertex `id` at `p`.
  void add(const Eigen::Vector3d& p, uint32_t id);
  /// Removes vertex `id`, which was added at `p`.
  void remove(const Eigen::Vector3d& p, uint32_t id);
  /// Number of vertices held.
  [[nodiscard]] size_t size() const;

  /// Ids of the `k` nearest vertices to `p`, nearest first. `query_id` is the query's own id when
  /// it is a vertex (kNone otherwise): GNAT prefers the element equal to the query among those
  /// closer than machine epsilon, so it takes part in the result's order.
  [[nodiscard]] std::vector<uint32_t> nearestK(const Eigen::Vector3d& p, size_t k,
                                               uint32_t query_id = kNone) const;
  /// Ids of the vertices within `radius` of `p`, nearest first (`query_id` as for nearestK).
  [[nodiscard]] std::vector<uint32_t> nearestR(const Eigen::Vector3d& p, double radius,
                                               uint32_t query_id = kNone) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace csqmi::planning::roadmap_detail
