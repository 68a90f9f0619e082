#include "roadmap_growth.hpp"

#include <algorithm>
#include <functional>

#include "roadmap_common.hpp"

namespace csqmi::planning::roadmap_detail {

RoadmapGrowth::RoadmapGrowth(const RoadmapContext& ctx, RoadmapGraph& graph)
    : ctx_(ctx), graph_(graph), rng_(ctx.cfg.seed) {}

// --- sampling ---

double RoadmapGrowth::u01() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

Eigen::Vector3d RoadmapGrowth::drawIn(const Eigen::AlignedBox3d& box) {
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) {
    p[k] = box.min()[k] + u01() * (box.max()[k] - box.min()[k]);
  }
  if (ctx_.ground()) p.z() = ctx_.cfg.ground_z_m;
  return p;
}

RoadmapGrowth::Focus RoadmapGrowth::focusBoxes(
    const std::vector<Eigen::AlignedBox3d>* focus) const {
  // Focus boxes clipped to the sampling box, weighted by area (ground) or volume (aerial).
  Focus out;
  if (focus == nullptr) return out;
  double total = 0.0;
  for (const auto& f : *focus) {
    Eigen::AlignedBox3d fz = f;
    if (ctx_.ground()) {
      // Ground: a focus region counts by its x, y (the body spans a slab above the floor).
      fz.min().z() = ctx_.cfg.ground_z_m;
      fz.max().z() = ctx_.cfg.ground_z_m;
    }
    const Eigen::AlignedBox3d b = fz.intersection(ctx_.sample_box);
    if (b.isEmpty()) continue;
    const Eigen::Vector3d s = b.sizes();
    const double w = ctx_.ground() ? s.x() * s.y() : s.prod();
    if (!(w > 0.0)) continue;
    total += w;
    out.boxes.push_back(b);
    out.cumulative.push_back(total);
  }
  return out;
}

std::vector<Eigen::Vector3d> RoadmapGrowth::drawSamples(size_t samples, const Focus& focus) {
  // Every sample is drawn first: the generator's sequence does not depend on validity.
  std::vector<Eigen::Vector3d> cand(samples);
  for (size_t i = 0; i < samples; ++i) {
    if (!focus.boxes.empty() && u01() < ctx_.cfg.focus_fraction) {
      const double u = u01() * focus.cumulative.back();
      const size_t j =
          std::min<size_t>(std::upper_bound(focus.cumulative.begin(), focus.cumulative.end(), u) -
                               focus.cumulative.begin(),
                           focus.boxes.size() - 1);
      cand[i] = drawIn(focus.boxes[j]);
    } else {
      cand[i] = drawIn(ctx_.sample_box);
    }
  }
  return cand;
}

bool RoadmapGrowth::crowded(const Eigen::Vector3d& p) const {
  if (graph_.index().size() == 0) return false;
  const RoadmapConfig& cfg = ctx_.cfg;
  const size_t k = std::max<size_t>(1, cfg.max_vertices_in_radius);
  const std::vector<uint32_t> nbh = graph_.index().nearestK(p, k);
  auto dist = [&](uint32_t q) { return (graph_.position(q) - p).norm(); };
  if (!nbh.empty() && dist(nbh.front()) < cfg.min_vertex_separation_m) return true;
  return cfg.max_vertices_in_radius > 0 && nbh.size() == k &&
         dist(nbh.back()) <= cfg.density_radius_m;
}

// --- grow ---

std::vector<uint32_t> RoadmapGrowth::addVertices(const ValidityOracle& oracle,
                                                 const std::vector<Eigen::Vector3d>& cand,
                                                 GrowStats& st) {
  const size_t n = cand.size();
  // Crowded places are dropped without an oracle call.
  std::vector<char> keep(n, 1);
  for (size_t i = 0; i < n; ++i) keep[i] = crowded(cand[i]) ? 0 : 1;
  // Validity, possibly on several threads.
  std::vector<char> valid(n, 0);
  parallelFor(n, ctx_.cfg.num_threads, [&](size_t i) {
    if (keep[i]) valid[i] = ctx_.body.vertexValid(oracle, cand[i]) ? 1 : 0;
  });
  // Accepted in sample order (separation also among this batch).
  std::vector<uint32_t> added;
  for (size_t i = 0; i < n; ++i) {
    if (!keep[i]) {
      ++st.too_close;
      continue;
    }
    if (!valid[i]) {
      ++st.invalid;
      continue;
    }
    if (crowded(cand[i])) {  // again, with this batch's vertices
      ++st.too_close;
      continue;
    }
    added.push_back(graph_.addVertex(cand[i]));
  }
  return added;
}

std::vector<RoadmapGrowth::Pair> RoadmapGrowth::nearestPairs(
    const std::vector<uint32_t>& added) const {
  std::vector<Pair> pairs;
  for (uint32_t v : added) {
    const Eigen::Vector3d& pv = graph_.position(v);
    for (uint32_t q : graph_.index().nearestK(pv, ctx_.cfg.k_neighbors + 1, v)) {
      if (q == v) continue;
      const Eigen::Vector3d& pu = graph_.position(q);
      if ((pu - pv).norm() > ctx_.cfg.max_edge_length_m) break;  // sorted by distance
      if (planarDistance(pu, pv) <= kTinyMove) continue;         // no heading defined
      pairs.emplace_back(std::min(v, q), std::max(v, q));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

std::vector<char> RoadmapGrowth::checkEdges(const ValidityOracle& oracle,
                                            const std::vector<Pair>& pairs) const {
  std::vector<char> ok(pairs.size(), 0);
  parallelFor(pairs.size(), ctx_.cfg.num_threads, [&](size_t i) {
    const Eigen::Vector3d& a = graph_.position(pairs[i].first);
    const Eigen::Vector3d& b = graph_.position(pairs[i].second);
    ok[i] = ctx_.body.edgeValid(oracle, a, b) ? 1 : 0;
  });
  return ok;
}

GrowStats RoadmapGrowth::grow(const ValidityOracle& oracle, size_t samples,
                              const std::vector<Eigen::AlignedBox3d>* focus) {
  GrowStats st;
  st.samples = samples;
  grown_once_ = true;
  // 1. Samples, 2. crowding, 3. validity, 4. accepted in sample order.
  const std::vector<Eigen::Vector3d> cand = drawSamples(samples, focusBoxes(focus));
  const std::vector<uint32_t> added = addVertices(oracle, cand, st);
  st.vertices_added = added.size();
  // 5. Candidate edges, 6. motion checks in parallel, 7. edges added in pair order.
  const std::vector<Pair> pairs = nearestPairs(added);
  const std::vector<char> ok = checkEdges(oracle, pairs);
  st.edges_checked = pairs.size();
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (!ok[i]) continue;
    graph_.addEdge(pairs[i].first, pairs[i].second);
    ++st.edges_added;
  }
  // 8. Useful cycles.
  if (ctx_.cfg.useful_cycle_attempts > 0) addUsefulCycles(oracle, added, st);
  graph_.rebuildCsr();
  return st;
}

// --- useful cycles ---

void RoadmapGrowth::addUsefulCycles(const ValidityOracle& oracle,
                                    const std::vector<uint32_t>& added, GrowStats& st) {
  // Useful cycles (Nieuwenhuisen & Overmars 2004): k nearest neighbours rarely straddle a door or
  // a gap between obstacles, so each new vertex also tries a few vertices within
  // useful_cycle_radius_m whose graph distance exceeds useful_cycle_stretch times the straight
  // line (or that it cannot reach at all). Chunks of vertices see the edges of earlier chunks, so
  // one door is not connected again and again.
  constexpr size_t kChunk = 32;
  for (size_t c0 = 0; c0 < added.size(); c0 += kChunk) {
    std::vector<Pair> tries;
    for (size_t i = c0; i < std::min(added.size(), c0 + kChunk); ++i) {
      if (!graph_.vertices()[added[i]].alive) continue;
      usefulCycleCandidates(added[i], tries);
    }
    std::sort(tries.begin(), tries.end());
    tries.erase(std::unique(tries.begin(), tries.end()), tries.end());
    const std::vector<char> tok = checkEdges(oracle, tries);
    st.edges_checked += tries.size();
    for (size_t i = 0; i < tries.size(); ++i) {
      if (!tok[i] || graph_.hasEdge(tries[i].first, tries[i].second)) continue;
      graph_.addEdge(tries[i].first, tries[i].second);
      ++st.edges_added;
    }
  }
}

std::vector<uint32_t> RoadmapGrowth::boundedDistances(uint32_t v, double bound) {
  local_dist_.resize(graph_.vertices().size(), kInf);
  std::vector<uint32_t> touched{v};
  local_dist_[v] = 0.0;
  auto& heap = local_heap_;  // a min-heap on (distance, vertex), storage reused
  heap.clear();
  heap.emplace_back(0.0, v);
  const auto later = std::greater<std::pair<double, uint32_t>>();
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    const auto [d, u] = heap.back();
    heap.pop_back();
    if (d > local_dist_[u]) continue;
    for (const RoadmapGraph::Link& k : graph_.links(u)) {
      const double nd = d + k.length_m;
      if (nd > bound || nd >= local_dist_[k.nb]) continue;
      if (local_dist_[k.nb] == kInf) touched.push_back(k.nb);
      local_dist_[k.nb] = nd;
      heap.emplace_back(nd, k.nb);
      std::push_heap(heap.begin(), heap.end(), later);
    }
  }
  return touched;
}

void RoadmapGrowth::usefulCycleCandidates(uint32_t v, std::vector<Pair>& out) {
  const Eigen::Vector3d& pv = graph_.position(v);
  const double radius = std::min(ctx_.cfg.useful_cycle_radius_m, ctx_.cfg.max_edge_length_m);
  const double stretch = ctx_.cfg.useful_cycle_stretch;
  const std::vector<uint32_t> nbh = graph_.index().nearestR(pv, radius, v);
  // Graph distances from v, bounded by stretch * radius.
  const std::vector<uint32_t> touched = boundedDistances(v, stretch * radius);
  std::vector<uint32_t> cand;
  for (uint32_t q : nbh) {
    const Eigen::Vector3d& pq = graph_.position(q);
    if (q == v || planarDistance(pq, pv) <= kTinyMove) continue;
    if (local_dist_[q] > stretch * ctx_.edgeLength(pq, pv)) cand.push_back(q);
  }
  for (uint32_t u : touched) local_dist_[u] = kInf;
  // Partial Fisher-Yates with the roadmap's generator: deterministic.
  const size_t n = std::min(cand.size(), ctx_.cfg.useful_cycle_attempts);
  for (size_t i = 0; i < n; ++i) {
    const size_t j = i + static_cast<size_t>(rng_() % (cand.size() - i));
    std::swap(cand[i], cand[j]);
    out.emplace_back(std::min(v, cand[i]), std::max(v, cand[i]));
  }
}

// --- invalidate ---

size_t RoadmapGrowth::invalidate(const ValidityOracle& oracle,
                                 const std::vector<Eigen::AlignedBox3d>& changed) {
  if (changed.empty()) return 0;
  auto touches = [&](const Eigen::AlignedBox3d& box) {
    for (const auto& c : changed) {
      if (box.intersects(c)) return true;
    }
    return false;
  };
  const auto& vertices = graph_.vertices();
  std::vector<uint32_t> vcheck;
  for (uint32_t v = 0; v < vertices.size(); ++v) {
    if (vertices[v].alive && touches(ctx_.body.sweptBox(vertices[v].p, vertices[v].p))) {
      vcheck.push_back(v);
    }
  }
  std::vector<char> vok(vcheck.size(), 0);
  parallelFor(vcheck.size(), ctx_.cfg.num_threads, [&](size_t i) {
    vok[i] = ctx_.body.vertexValid(oracle, vertices[vcheck[i]].p) ? 1 : 0;
  });
  size_t removed = 0;
  for (size_t i = 0; i < vcheck.size(); ++i) {
    if (vok[i]) continue;
    removed += 1 + graph_.links(vcheck[i]).size();
    graph_.killVertex(vcheck[i]);
  }
  std::vector<Pair> echeck_ends;
  std::vector<uint32_t> echeck;
  for (uint32_t e = 0; e < graph_.edges().size(); ++e) {
    const RoadmapGraph::Edge& edge = graph_.edges()[e];
    if (edge.alive && touches(edge.aabb)) {
      echeck.push_back(e);
      echeck_ends.emplace_back(edge.a, edge.b);
    }
  }
  const std::vector<char> eok = checkEdges(oracle, echeck_ends);
  for (size_t i = 0; i < echeck.size(); ++i) {
    if (eok[i]) continue;
    graph_.killEdge(echeck[i]);
    ++removed;
  }
  graph_.rebuildCsr();
  return removed;
}

}  // namespace csqmi::planning::roadmap_detail
