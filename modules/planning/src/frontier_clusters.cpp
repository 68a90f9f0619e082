#include <algorithm>
#include <utility>
#include <vector>

#include "csqmi/planning/frontiers.hpp"
#include "frontier_support.hpp"

namespace csqmi::planning {

using detail::BlockCache;
using detail::kDirs;
using mapping::OccupancyMap;
using mapping::VoxelKey;

uint64_t FrontierTracker::bucketOf(const VoxelKey& k) const {
  // >> of a negative int32 is an arithmetic shift (implementation-defined before C++20, arithmetic
  // in g++ and clang): floor(k / 2^shift).
  return mapping::packKey(
      VoxelKey(k.x >> bucket_shift_, k.y >> bucket_shift_, k.z >> bucket_shift_));
}

void FrontierTracker::clearClusters() {
  clusters_.clear();
  seed_heads_.reset(16);
  seed_nodes_.clear();
  seed_free_.clear();
}

void FrontierTracker::addSeed(const FrontierCluster& c) {
  uint32_t node;
  if (!seed_free_.empty()) {
    node = seed_free_.back();
    seed_free_.pop_back();
  } else {
    node = static_cast<uint32_t>(seed_nodes_.size());
    seed_nodes_.emplace_back();
  }
  const uint64_t bucket = bucketOf(c.seed);
  uint64_t* head = seed_heads_.find(bucket);
  seed_nodes_[node] = {c.seed, head ? static_cast<uint32_t>(*head) : kNoNode, c.id};
  if (head) {
    *head = node;
  } else {
    seed_heads_.insert(bucket, node);
  }
}

void FrontierTracker::removeSeed(const FrontierCluster& c) {
  const uint64_t bucket = bucketOf(c.seed);
  uint64_t* head = seed_heads_.find(bucket);
  if (head == nullptr) return;
  uint32_t prev = kNoNode;
  for (uint32_t n = static_cast<uint32_t>(*head); n != kNoNode; prev = n, n = seed_nodes_[n].next) {
    if (seed_nodes_[n].id != c.id) continue;
    if (prev == kNoNode) {
      if (seed_nodes_[n].next == kNoNode) {
        seed_heads_.erase(bucket);
      } else {
        *head = seed_nodes_[n].next;
      }
    } else {
      seed_nodes_[prev].next = seed_nodes_[n].next;
    }
    seed_free_.push_back(n);
    return;
  }
}

FrontierCluster* FrontierTracker::findCluster(uint64_t id) {
  auto it = std::lower_bound(clusters_.begin(), clusters_.end(), id,
                             [](const FrontierCluster& c, uint64_t v) { return c.id < v; });
  return (it != clusters_.end() && it->id == id) ? &*it : nullptr;
}

const FrontierCluster* FrontierTracker::cluster(uint64_t id) const {
  return const_cast<FrontierTracker*>(this)->findCluster(id);
}

uint64_t FrontierTracker::clusterOf(const VoxelKey& k) const {
  if (!mapping::isValidKey(k)) return 0;
  const uint64_t* v = frontier_.find(mapping::packKey(k));
  return v ? *v : 0;
}

std::vector<VoxelKey> FrontierTracker::frontierCells() const {
  std::vector<uint64_t> packed;
  packed.reserve(frontier_.size());
  frontier_.forEach([&](uint64_t p, uint64_t) { packed.push_back(p); });
  std::sort(packed.begin(), packed.end());
  std::vector<VoxelKey> out;
  out.reserve(packed.size());
  for (uint64_t p : packed) out.push_back(mapping::unpackKey(p));
  return out;
}

void FrontierTracker::computeFreeSide(const OccupancyMap& map, FrontierCluster* c) const {
  BlockCache acc(map);
  const float occ = map.logOddsParams().occupied;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  size_t faces = 0;
  for (const VoxelKey& k : c->cells) {
    const auto nbs = mapping::neighbors6(k);
    for (int d = 0; d < 6; ++d) {
      const float* v = acc.findLogOdds(nbs[d]);
      if (v != nullptr && !(*v > occ)) {
        sum += kDirs[d];
        ++faces;
      }
    }
  }
  const double n = sum.norm();
  c->free_side = n > 1e-9 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero();
  c->free_faces = faces;
}

void FrontierTracker::finishCluster(const OccupancyMap& map, FrontierCluster* c) const {
  const double res = resolution_m_;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  VoxelKey lo = c->cells.front(), hi = c->cells.front();
  for (const VoxelKey& k : c->cells) {
    sum += mapping::keyToCenter(k, res);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], k[a]);
      hi[a] = std::max(hi[a], k[a]);
    }
  }
  c->centroid = sum / static_cast<double>(c->cells.size());
  c->bounds =
      Eigen::AlignedBox3d(mapping::keyToMinCorner(lo, res),
                          mapping::keyToMinCorner(VoxelKey(hi.x + 1, hi.y + 1, hi.z + 1), res));
  c->small = c->cells.size() < config_.min_cluster_cells;
  computeFreeSide(map, c);
}

std::vector<uint64_t> FrontierTracker::dirtyClusters() const {
  // (a) Clusters that lost a cell.
  std::vector<uint64_t> dirty;
  for (const Removed& r : removed_)
    if (r.cluster_id != 0) dirty.push_back(r.cluster_id);
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  auto isDirty = [&](uint64_t id) { return std::binary_search(dirty.begin(), dirty.end(), id); };

  // (b) Clusters whose seed has a new frontier cell within the radius (greedy would have taken
  // it). Seeds are bucketed on a grid of edge 2^bucket_shift_ >= the radius in cells, so such seeds
  // lie in the 27 buckets around the new cell's bucket. New cells are grouped by bucket first.
  if (added_.empty() || clusters_.empty()) return dirty;
  std::vector<std::pair<uint64_t, uint64_t>> by_bucket;  // (bucket, packed cell)
  by_bucket.reserve(added_.size());
  for (uint64_t p : added_) by_bucket.emplace_back(bucketOf(mapping::unpackKey(p)), p);
  std::sort(by_bucket.begin(), by_bucket.end());
  std::vector<uint64_t> gained;
  for (size_t g0 = 0; g0 < by_bucket.size();) {
    size_t g1 = g0;
    while (g1 < by_bucket.size() && by_bucket[g1].first == by_bucket[g0].first) ++g1;
    const VoxelKey b = mapping::unpackKey(by_bucket[g0].first);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const VoxelKey nb(b.x + dx, b.y + dy, b.z + dz);
          if (!mapping::isValidKey(nb)) continue;
          const uint64_t* head = seed_heads_.find(mapping::packKey(nb));
          if (head == nullptr) continue;
          for (uint32_t n = static_cast<uint32_t>(*head); n != kNoNode; n = seed_nodes_[n].next) {
            const SeedNode& sn = seed_nodes_[n];
            if (isDirty(sn.id)) continue;
            for (size_t g = g0; g < g1; ++g) {
              if (withinRadius(sn.seed, mapping::unpackKey(by_bucket[g].second))) {
                gained.push_back(sn.id);
                break;
              }
            }
          }
        }
    g0 = g1;
  }
  if (!gained.empty()) {
    dirty.insert(dirty.end(), gained.begin(), gained.end());
    std::sort(dirty.begin(), dirty.end());
    dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  }
  return dirty;
}

std::vector<uint64_t> FrontierTracker::dissolve(const std::vector<uint64_t>& dirty,
                                                FrontierUpdate* out) {
  // The remaining cells of dirty clusters (those not removed from the frontier set) go back to
  // the pool with the new frontier cells.
  auto isDirty = [&](uint64_t id) { return std::binary_search(dirty.begin(), dirty.end(), id); };
  std::vector<uint64_t> gone;
  gone.reserve(removed_.size());
  for (const Removed& r : removed_) gone.push_back(r.packed);
  std::sort(gone.begin(), gone.end());
  std::vector<uint64_t> pool = added_;
  for (uint64_t id : dirty) {
    FrontierCluster* c = findCluster(id);
    if (c == nullptr) continue;
    removeSeed(*c);
    for (const VoxelKey& k : c->cells) {
      const uint64_t p = mapping::packKey(k);
      if (!std::binary_search(gone.begin(), gone.end(), p)) pool.push_back(p);
    }
    out->clusters_removed.push_back(id);
  }
  if (!dirty.empty()) {  // one stable pass keeps clusters_ sorted by id
    clusters_.erase(std::remove_if(clusters_.begin(), clusters_.end(),
                                   [&](const FrontierCluster& c) { return isDirty(c.id); }),
                    clusters_.end());
  }
  std::sort(out->clusters_removed.begin(), out->clusters_removed.end());
  return pool;
}

void FrontierTracker::refreshTouched(const OccupancyMap& map, const std::vector<uint64_t>& dirty,
                                     FrontierUpdate* out) {
  // Kept clusters next to a change: recompute the free side (cells and id unchanged).
  std::sort(touched_.begin(), touched_.end());
  touched_.erase(std::unique(touched_.begin(), touched_.end()), touched_.end());
  for (uint64_t id : touched_) {
    if (id == 0 || std::binary_search(dirty.begin(), dirty.end(), id)) continue;
    FrontierCluster* c = findCluster(id);
    if (c == nullptr) continue;
    const Eigen::Vector3d before = c->free_side;
    const size_t faces = c->free_faces;
    computeFreeSide(map, c);
    if (c->free_faces != faces || c->free_side != before) out->clusters_refreshed.push_back(id);
  }
}

void FrontierTracker::bucketPool(const std::vector<uint64_t>& pool) {
  const size_t n = pool.size();
  pool_keys_.resize(n);
  pool_order_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    pool_keys_[i] = mapping::unpackKey(pool[i]);
    pool_order_[i] = {bucketOf(pool_keys_[i]), static_cast<uint32_t>(i)};
  }
  std::sort(pool_order_.begin(), pool_order_.end());
  pool_buckets_.reset(n);
  for (size_t a = 0; a < n;) {
    size_t b = a;
    while (b < n && pool_order_[b].first == pool_order_[a].first) ++b;
    pool_buckets_.insert(pool_order_[a].first, (static_cast<uint64_t>(a) << 32) | b);
    a = b;
  }
  pool_taken_.assign(n, 0);
}

void FrontierTracker::takeWithinRadius(size_t idx, std::vector<uint32_t>* members) {
  pool_taken_[idx] = 1;
  const VoxelKey seed = pool_keys_[idx];
  members->assign(1, static_cast<uint32_t>(idx));
  const VoxelKey sb = mapping::unpackKey(bucketOf(seed));
  // Every untaken pool cell has a larger packed key than the seed, so z >= seed.z (packKey is
  // z-major): the buckets below the seed's hold none.
  for (int dz = 0; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const VoxelKey nb(sb.x + dx, sb.y + dy, sb.z + dz);
        if (!mapping::isValidKey(nb)) continue;
        const uint64_t* range = pool_buckets_.find(mapping::packKey(nb));
        if (range == nullptr) continue;
        for (size_t t = *range >> 32, e = *range & 0xFFFFFFFFu; t < e; ++t) {
          const uint32_t j = pool_order_[t].second;
          if (!pool_taken_[j] && withinRadius(seed, pool_keys_[j])) {
            pool_taken_[j] = 1;
            members->push_back(j);
          }
        }
      }
  std::sort(members->begin(), members->end());  // pool order = ascending packed key
}

void FrontierTracker::clusterPool(const OccupancyMap& map, std::vector<uint64_t> pool,
                                  FrontierUpdate* out) {
  // Greedy clustering of the pool (Charrow et al. 2015, Sect. V): the smallest packed key still
  // unclustered is the seed; it takes every unclustered pool cell within the radius. Pool cells
  // are bucketed on the same grid as the seeds (bucket edge >= the radius in cells), so the cells
  // within the radius of a seed lie in the 27 buckets around the seed's bucket.
  std::sort(pool.begin(), pool.end());
  pool.erase(std::unique(pool.begin(), pool.end()), pool.end());
  bucketPool(pool);
  std::vector<uint32_t> members;
  for (size_t idx = 0; idx < pool.size(); ++idx) {
    if (pool_taken_[idx]) continue;
    takeWithinRadius(idx, &members);
    FrontierCluster c;
    c.id = next_id_++;
    c.seed = pool_keys_[idx];
    c.cells.reserve(members.size());
    for (uint32_t j : members) {
      c.cells.push_back(pool_keys_[j]);
      if (uint64_t* v = frontier_.find(pool[j])) *v = c.id;
    }
    finishCluster(map, &c);
    addSeed(c);
    out->clusters_added.push_back(c.id);
    clusters_.push_back(std::move(c));  // ids increase: clusters_ stays sorted by id
  }
}

void FrontierTracker::maintainClusters(const OccupancyMap& map, FrontierUpdate* out) {
  const std::vector<uint64_t> dirty = dirtyClusters();
  std::vector<uint64_t> pool = dissolve(dirty, out);
  refreshTouched(map, dirty, out);
  clusterPool(map, std::move(pool), out);
}

std::vector<VoxelKey> freeNeighbors(const OccupancyMap& map, const FrontierCluster& cluster) {
  BlockCache acc(map);
  const float occ = map.logOddsParams().occupied;
  std::vector<uint64_t> packed;
  for (const VoxelKey& k : cluster.cells) {
    for (const VoxelKey& n : mapping::neighbors6(k)) {
      const float* v = acc.findLogOdds(n);
      if (v != nullptr && !(*v > occ)) packed.push_back(mapping::packKey(n));
    }
  }
  std::sort(packed.begin(), packed.end());
  packed.erase(std::unique(packed.begin(), packed.end()), packed.end());
  std::vector<VoxelKey> out;
  out.reserve(packed.size());
  for (uint64_t p : packed) out.push_back(mapping::unpackKey(p));
  return out;
}

}  // namespace csqmi::planning
