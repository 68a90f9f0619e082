#pragma once
/// @file The roadmap's persistent graph: vertices (base positions), undirected edges (straight
/// motions) with their swept boxes, adjacency lists, the compressed arcs the search runs on, and
/// the nearest-neighbour index of the live vertices. Private to modules/planning/src.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "roadmap_context.hpp"
#include "roadmap_nn.hpp"

namespace csqmi::planning::roadmap_detail {

/// Vertices and edges are never erased, only marked dead (ids stay stable); dead ones are out of
/// the adjacency lists, the arcs and the index.
class RoadmapGraph {
 public:
  /// A base position (a vertex carries no yaw: roadmap.hpp).
  struct Vertex {
    Eigen::Vector3d p;
    bool alive = true;
  };
  /// An undirected edge; its motion was checked at its heading of travel.
  struct Edge {
    uint32_t a = 0, b = 0;
    double length_m = 0.0;     ///< planar (ground) or 3D (aerial)
    Eigen::AlignedBox3d aabb;  ///< swept body, for invalidate()
    bool alive = true;
  };
  /// One entry of a vertex's adjacency list.
  struct Link {
    uint32_t edge;
    uint32_t nb;  ///< the other end
    double length_m;
  };
  /// Directed edges (arcs) grouped by source vertex: the states of the line-graph search.
  struct Csr {
    std::vector<uint32_t> first;   ///< per vertex id, size V + 1
    std::vector<uint32_t> target;  ///< per arc
    std::vector<uint32_t> rev;     ///< the opposite arc
    std::vector<double> heading;   ///< heading of travel
    std::vector<double> drive_s;   ///< ground: length / v; aerial: max(length / v, |dz| / climb)
  };

  /// An empty graph; `ctx` must outlive it.
  explicit RoadmapGraph(const RoadmapContext& ctx);

  /// Adds a vertex at `p` (also to the index); returns its id.
  uint32_t addVertex(const Eigen::Vector3d& p);
  /// Adds the edge a - b (its motion checked by the caller).
  void addEdge(uint32_t a, uint32_t b);
  /// Marks edge `id` dead and drops it from its ends' adjacency lists (no-op when dead).
  void killEdge(uint32_t id);
  /// Marks vertex `v` and its edges dead and drops it from the index (no-op when dead).
  void killVertex(uint32_t v);
  /// Rebuilds the arcs from the live edges (after every change, before the next search).
  void rebuildCsr();

  /// True when an edge joins a and b.
  [[nodiscard]] bool hasEdge(uint32_t a, uint32_t b) const;

  /// Every vertex ever added, by id (dead ones included).
  [[nodiscard]] const std::vector<Vertex>& vertices() const { return vertices_; }
  /// Position of vertex `v`.
  [[nodiscard]] const Eigen::Vector3d& position(uint32_t v) const { return vertices_[v].p; }
  /// Every edge ever added, by id (dead ones included).
  [[nodiscard]] const std::vector<Edge>& edges() const { return edges_; }
  /// The live edges at `v`.
  [[nodiscard]] const std::vector<Link>& links(uint32_t v) const { return adj_[v]; }
  /// The arcs as of the last rebuildCsr().
  [[nodiscard]] const Csr& csr() const { return csr_; }
  /// Number of arcs (twice the live edges at the last rebuildCsr()).
  [[nodiscard]] uint32_t numArcs() const { return static_cast<uint32_t>(csr_.target.size()); }
  /// The nearest-neighbour index of the live vertices.
  [[nodiscard]] const VertexIndex& index() const { return index_; }
  /// Number of live vertices.
  [[nodiscard]] size_t liveVertices() const { return live_vertices_; }
  /// Number of live edges.
  [[nodiscard]] size_t liveEdges() const { return live_edges_; }

 private:
  const RoadmapContext& ctx_;
  std::vector<Vertex> vertices_;
  std::vector<Edge> edges_;
  std::vector<std::vector<Link>> adj_;  // incident live edges per vertex
  size_t live_vertices_ = 0;
  size_t live_edges_ = 0;
  Csr csr_;
  VertexIndex index_;
};

}  // namespace csqmi::planning::roadmap_detail
