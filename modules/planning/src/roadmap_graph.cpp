#include "roadmap_graph.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "roadmap_common.hpp"

namespace csqmi::planning::roadmap_detail {

RoadmapGraph::RoadmapGraph(const RoadmapContext& ctx) : ctx_(ctx) { rebuildCsr(); }

uint32_t RoadmapGraph::addVertex(const Eigen::Vector3d& p) {
  const auto id = static_cast<uint32_t>(vertices_.size());
  vertices_.push_back({p, true});
  adj_.emplace_back();
  index_.add(p, id);
  ++live_vertices_;
  return id;
}

void RoadmapGraph::addEdge(uint32_t a, uint32_t b) {
  const auto id = static_cast<uint32_t>(edges_.size());
  const Eigen::Vector3d& pa = vertices_[a].p;
  const Eigen::Vector3d& pb = vertices_[b].p;
  Edge e;
  e.a = a;
  e.b = b;
  e.length_m = ctx_.edgeLength(pa, pb);
  e.aabb = ctx_.body.sweptBox(pa, pb);
  edges_.push_back(e);
  adj_[a].push_back({id, b, e.length_m});
  adj_[b].push_back({id, a, e.length_m});
  ++live_edges_;
}

void RoadmapGraph::killEdge(uint32_t id) {
  Edge& e = edges_[id];
  if (!e.alive) return;
  e.alive = false;
  for (uint32_t v : {e.a, e.b}) {
    auto& l = adj_[v];
    l.erase(std::remove_if(l.begin(), l.end(), [id](const Link& k) { return k.edge == id; }),
            l.end());
  }
  --live_edges_;
}

void RoadmapGraph::killVertex(uint32_t v) {
  if (!vertices_[v].alive) return;
  const std::vector<Link> incident = adj_[v];
  for (const Link& k : incident) killEdge(k.edge);
  vertices_[v].alive = false;
  index_.remove(vertices_[v].p, v);
  --live_vertices_;
}

void RoadmapGraph::rebuildCsr() {
  const size_t nv = vertices_.size();
  Csr c;
  c.first.assign(nv + 1, 0);
  for (const Edge& e : edges_) {
    if (!e.alive) continue;
    ++c.first[e.a + 1];
    ++c.first[e.b + 1];
  }
  for (size_t v = 0; v < nv; ++v) c.first[v + 1] += c.first[v];
  const size_t na = c.first[nv];
  c.target.resize(na);
  c.rev.resize(na);
  c.heading.resize(na);
  c.drive_s.resize(na);
  std::vector<uint32_t> pos(c.first.begin(), c.first.end() - 1);
  const MotionLimits& L = ctx_.robot.limits;
  const bool ground = ctx_.ground();
  auto fill = [&](uint32_t arc, uint32_t from, uint32_t to, double length) {
    const Eigen::Vector3d& a = vertices_[from].p;
    const Eigen::Vector3d& b = vertices_[to].p;
    c.target[arc] = to;
    c.heading[arc] = headingOf(a.x(), a.y(), b.x(), b.y());
    if (ground) {
      c.drive_s[arc] = length / L.speed_mps;
    } else {
      c.drive_s[arc] = std::max(length / L.speed_mps, std::abs(b.z() - a.z()) / L.climb_rate_mps);
    }
  };
  for (const Edge& e : edges_) {
    if (!e.alive) continue;
    const uint32_t ab = pos[e.a]++;
    const uint32_t ba = pos[e.b]++;
    fill(ab, e.a, e.b, e.length_m);
    fill(ba, e.b, e.a, e.length_m);
    c.rev[ab] = ba;
    c.rev[ba] = ab;
  }
  csr_ = std::move(c);
}

bool RoadmapGraph::hasEdge(uint32_t a, uint32_t b) const {
  for (const Link& k : adj_[a]) {
    if (k.nb == b) return true;
  }
  return false;
}

}  // namespace csqmi::planning::roadmap_detail
