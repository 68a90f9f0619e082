#include "csqmi/mapping/scan_integrator.hpp"

#include <algorithm>
#include <cstring>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"

namespace csqmi::mapping {

namespace {
// Largest scratch box (cells, one byte each) kept dense; larger scans use a sparse scratch.
constexpr int64_t kMaxDenseScratchCells = int64_t{1} << 25;  // 32 MiB
constexpr uint8_t kMarkMiss = 1;
constexpr uint8_t kMarkHit = 2;
constexpr uint64_t kEmptySlot = ~uint64_t{0};
inline size_t slotHash(uint64_t k) {
  k *= 0x9E3779B97F4A7C15ull;
  return static_cast<size_t>(k ^ (k >> 29));
}

// Largest multiple of the block edge <= v (two's complement mask; no shift of a negative value).
int32_t floorToBlock(int32_t v) { return v & ~(kBlockEdge - 1); }

std::string pointText(size_t i, const Eigen::Vector3d& p) {
  std::ostringstream os;
  os.precision(10);
  os << "point " << i << " at world (" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}
}  // namespace

void IntegratorConfig::validate() const {
  Validator v("scan integrator config");
  v.requireFinite(max_range_m, "max_range_m");
  v.requireNonNegative(min_range_m, "min_range_m");
  if (max_range_m > 0.0 && std::isfinite(min_range_m)) {
    v.check(min_range_m < max_range_m, "min_range_m", "must be below max_range_m");
  }
  v.throwIfInvalid();
}

ScanStats& ScanStats::operator+=(const ScanStats& o) {
  points_in += o.points_in;
  points_used += o.points_used;
  dropped_nonfinite += o.dropped_nonfinite;
  dropped_min_range += o.dropped_min_range;
  truncated_max_range += o.truncated_max_range;
  cells_free += o.cells_free;
  cells_occupied += o.cells_occupied;
  return *this;
}

ScanIntegrator::ScanIntegrator(OccupancyMap& map, const IntegratorConfig& config)
    : map_(&map), config_(config) {
  config_.validate();
}

ScanStats ScanIntegrator::integrate(const float* points, size_t count, size_t stride_floats,
                                    const Pose& T_W_S) {
  ScanStats st;
  st.points_in = count;
  changed_.clear();
  if (!isFinite(T_W_S)) throw InvalidArgument("scan pose T_W_S is not finite");
  if (count > 0 && points == nullptr) throw InvalidArgument("scan: null point buffer");
  if (stride_floats < 3) throw InvalidArgument("scan: point stride must be >= 3 floats");

  const double res = map_->resolution();
  const Eigen::Vector3d origin = T_W_S.translation();
  VoxelKey key_origin;
  if (!map_->coordToKeyChecked(origin, &key_origin)) {
    std::ostringstream os;
    os << "sensor origin (" << origin.transpose() << ") is outside the map's key range";
    throw OutOfRange(os.str());
  }
  const Eigen::Matrix3d R = T_W_S.linear();
  const bool limited = config_.max_range_m > 0.0;
  const double max_range = config_.max_range_m;
  const double min_range = config_.min_range_m;

  if (config_.discretize) {
    seen_.assign(size_t{1} << 14, kEmptySlot);
    seen_size_ = 0;
  }

  // Pass 1: transform, filter, and compute every key. Nothing touches the map until all points
  // are known to be valid, so an out-of-range point leaves the map unchanged.
  rays_.clear();
  rays_.reserve(count);
  const double min_range_sq = min_range * min_range;
  const double max_range_sq = limited ? max_range * max_range : 0.0;
  VoxelKey prev_key(kKeyLimit, kKeyLimit, kKeyLimit);  // invalid: never equal to a real key
  for (size_t i = 0; i < count; ++i) {
    const float* s = points + i * stride_floats;
    if (!(std::isfinite(s[0]) && std::isfinite(s[1]) && std::isfinite(s[2]))) {
      ++st.dropped_nonfinite;
      continue;
    }
    Eigen::Vector3d p = R * Eigen::Vector3d(s[0], s[1], s[2]) + origin;
    if (config_.discretize) {
      VoxelKey k;
      if (!map_->coordToKeyChecked(p, &k)) {
        throw OutOfRange(pointText(i, p) + " is outside the map's key range");
      }
      // Neighbouring pixels of an organized cloud often share a cell: skip the set lookup.
      if (k == prev_key) continue;
      prev_key = k;
      bool inserted;
      insertDiscretized(k, &inserted);
      if (!inserted) continue;
      p = keyToCenter(k, res);  // OctoMap's computeDiscreteUpdate: rays end at cell centres
    }
    const Eigen::Vector3d d = p - origin;
    const double dist_sq = d.squaredNorm();
    if (dist_sq < min_range_sq) {
      ++st.dropped_min_range;
      continue;
    }
    Ray r;
    r.hit = !(limited && dist_sq > max_range_sq);
    if (r.hit) {
      r.end = p;
    } else {
      r.end = origin + d * (max_range / std::sqrt(dist_sq));
      ++st.truncated_max_range;
    }
    if (!map_->coordToKeyChecked(r.end, &r.key)) {
      throw OutOfRange(pointText(i, r.end) + " is outside the map's key range");
    }
    rays_.push_back(r);
  }
  st.points_used = rays_.size();
  if (rays_.empty()) return st;

  // Scratch box: block-aligned bounds of every key touched this scan.
  VoxelKey lo = key_origin, hi = key_origin;
  for (const Ray& r : rays_) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], r.key[a]);
      hi[a] = std::max(hi[a], r.key[a]);
    }
  }
  int64_t volume = 1;
  for (int a = 0; a < 3; ++a) {
    lo[a] = floorToBlock(lo[a]);
    const int64_t extent = static_cast<int64_t>(floorToBlock(hi[a])) + kBlockEdge - lo[a];
    scratch_dims_[a] = extent;
    volume *= extent;
  }
  scratch_min_ = lo;

  if (volume <= kMaxDenseScratchCells) {
    if (static_cast<int64_t>(scratch_.size()) < volume) scratch_.resize(volume, 0);
    unsigned threads = config_.num_threads == 0 ? std::max(1u, std::thread::hardware_concurrency())
                                                : config_.num_threads;
    if (rays_.size() < 20000) threads = 1;  // not worth a thread
    if (threads == 1) {
      markDense(origin, key_origin, 0, rays_.size());
    } else {
      std::vector<std::thread> pool;
      const size_t chunk = (rays_.size() + threads - 1) / threads;
      for (unsigned t = 1; t < threads; ++t) {
        const size_t b = std::min(rays_.size(), t * chunk), e = std::min(rays_.size(), b + chunk);
        pool.emplace_back(
            [this, &origin, &key_origin, b, e] { markDense(origin, key_origin, b, e); });
      }
      markDense(origin, key_origin, 0, std::min(rays_.size(), chunk));
      for (auto& th : pool) th.join();
    }
    // Hits last, single-threaded: a hit wins over a miss in the same scan.
    {
      uint8_t* s = scratch_.data();
      const int64_t sx = scratch_dims_[0];
      const int64_t sxy = scratch_dims_[0] * scratch_dims_[1];
      for (const Ray& r : rays_) {
        if (r.hit) s[(r.key.x - lo.x) + (r.key.y - lo.y) * sx + (r.key.z - lo.z) * sxy] |= kMarkHit;
      }
    }
    applyScratch(&st);
  } else {
    // Sparse scratch for scans spanning a huge box (unlimited range, far points).
    std::unordered_map<uint64_t, std::array<uint8_t, kBlockCells>> sparse;
    uint64_t last_key = ~uint64_t{0};
    std::array<uint8_t, kBlockCells>* last = nullptr;
    auto mark = [&](const VoxelKey& k, uint8_t m) {
      const uint64_t bk = packBlockKey(blockOf(k));
      if (bk != last_key) {
        auto it = sparse.find(bk);
        if (it == sparse.end()) {
          it = sparse.emplace(bk, std::array<uint8_t, kBlockCells>{}).first;
        }
        last = &it->second;
        last_key = bk;
      }
      (*last)[cellIndexInBlock(k)] |= m;
    };
    for (const Ray& r : rays_) {
      forEachSegmentKey(origin, r.end, key_origin, r.key, res,
                        [&](const VoxelKey& k) { mark(k, kMarkMiss); });
      if (r.hit) mark(r.key, kMarkHit);
    }
    for (auto& [packed, marks] : sparse) {
      constexpr int64_t off = kKeyLimit >> kBlockBits;
      const BlockKey bk{static_cast<int32_t>(static_cast<int64_t>(packed & 0x3FFFF) - off),
                        static_cast<int32_t>(static_cast<int64_t>((packed >> 18) & 0x3FFFF) - off),
                        static_cast<int32_t>(static_cast<int64_t>((packed >> 36) & 0x3FFFF) - off)};
      Block& b = map_->getOrCreateBlock(bk);
      for (int c = 0; c < kBlockCells; ++c) {
        const uint8_t m = marks[c];
        if (m == 0) continue;
        applyMark(b, c, m, &st);
      }
    }
  }
  return st;
}

void ScanIntegrator::insertDiscretized(const VoxelKey& k, bool* inserted) {
  if (2 * (seen_size_ + 1) > seen_.size()) {
    std::vector<uint64_t> old(seen_.size() * 2, kEmptySlot);
    old.swap(seen_);
    const size_t mask = seen_.size() - 1;
    for (uint64_t v : old) {
      if (v == kEmptySlot) continue;
      size_t h = slotHash(v) & mask;
      while (seen_[h] != kEmptySlot) h = (h + 1) & mask;
      seen_[h] = v;
    }
  }
  const uint64_t packed = packKey(k);
  const size_t mask = seen_.size() - 1;
  size_t h = slotHash(packed) & mask;
  while (seen_[h] != kEmptySlot) {
    if (seen_[h] == packed) {
      *inserted = false;
      return;
    }
    h = (h + 1) & mask;
  }
  seen_[h] = packed;
  ++seen_size_;
  *inserted = true;
}

// Marks the cells of rays [begin, end) as misses in the dense scratch: the cells of
// forEachSegmentKey (ray_traversal.hpp) with the same fixed-point crossing distances, tie rule and
// step count, visited slab by slab (about 2x faster than the step-by-step loop, whose axis choice
// is an unpredictable branch on diagonal rays). test_scan_integrator checks the result against a
// reference built on forEachSegmentKey. Several
// threads may run it on disjoint ray ranges: they only ever store the value kMarkMiss into
// bytes whose other bits are still clear, so the relaxed atomic stores cannot lose anything.
void ScanIntegrator::markDense(const Eigen::Vector3d& origin, const VoxelKey& ko, size_t begin,
                               size_t end) {
  uint8_t* s = scratch_.data();
  const double res = map_->resolution();
  const int64_t axis_stride[3] = {1, scratch_dims_[0], scratch_dims_[0] * scratch_dims_[1]};
  const int64_t origin_index = (ko.x - scratch_min_.x) + (ko.y - scratch_min_.y) * axis_stride[1] +
                               (ko.z - scratch_min_.z) * axis_stride[2];
  using detail::kFixedFar;
  for (size_t r = begin; r < end; ++r) {
    const Ray& ray = rays_[r];
    const detail::SegmentDda d = detail::setupSegment(origin, ray.end, ko, ray.key, res);
    if (d.n == 0) continue;
    // Walk one slab of the dominant axis `a` per iteration. Within a slab the ray crosses at most
    // one border of each other axis (their crossings are spaced at least as far apart as a's),
    // so a slab is 1 to 3 cells, in an order decided by comparing crossing distances exactly as
    // forEachSegmentKey does: axis i steps before j when t_i < t_j, or when t_i == t_j and i is the
    // later axis (OctoMap's tie rule). Cells are marked unconditionally (a repeated mark of the
    // same cell is harmless), so the loop has no data-dependent branches.
    // The dominant axis has the smallest crossing spacing, so no other axis crosses twice in one
    // of its slabs; the rare exception (an exact tie at the very first crossing) is detected and
    // finished by the step-by-step loop below.
    int a = 0;
    if (d.t_delta[1] < d.t_delta[a]) a = 1;
    if (d.t_delta[2] < d.t_delta[a]) a = 2;
    const int b = a == 0 ? 1 : 0;
    const int c = a == 2 ? 1 : 2;  // b < c
    int64_t ta = d.t_max[a], tb = d.t_max[b], tc = d.t_max[c];
    const int64_t da = d.t_delta[a], db = d.t_delta[b], dc = d.t_delta[c];
    int64_t ra = d.remaining[a], rb = d.remaining[b], rc = d.remaining[c];
    const int64_t sa = d.step[a] * axis_stride[a], sb = d.step[b] * axis_stride[b],
                  sc = d.step[c] * axis_stride[c];
    if (rb == 0) tb = kFixedFar;
    if (rc == 0) tc = kFixedFar;
    // "t_b <= t_a" when b is the later axis, else "t_b < t_a"; as one integer compare.
    const int64_t eb = b > a ? 1 : 0, ec = c > a ? 1 : 0;
    int64_t idx = origin_index;
    int64_t left = d.n;  // steps still to take before arriving at the end cell
    // Masks (all ones or zero) instead of conditionals: GCC turns the ternaries into branches,
    // which mispredict on every other step of a diagonal ray.
    for (; ra > 0; --ra) {
      const int64_t mb = -static_cast<int64_t>(tb < ta + eb);
      const int64_t mc = -static_cast<int64_t>(tc < ta + ec);
      const int64_t mf = -static_cast<int64_t>(tb < tc);  // b crosses first; a tie goes to c
      const int64_t xb = sb & mb, xc = sc & mc;
      __atomic_store_n(&s[idx], kMarkMiss, __ATOMIC_RELAXED);
      idx += (xb & mf) | (xc & ~mf);
      __atomic_store_n(&s[idx], kMarkMiss, __ATOMIC_RELAXED);
      idx += (xc & mf) | (xb & ~mf);
      __atomic_store_n(&s[idx], kMarkMiss, __ATOMIC_RELAXED);
      tb += db & mb;
      tc += dc & mc;
      rb += mb;
      rc += mc;
      left += mb + mc;
      // An axis with no crossing left moves beyond any reachable distance (t < 2^60 < kFixedFar).
      tb |= kFixedFar & -static_cast<int64_t>(rb == 0);
      tc |= kFixedFar & -static_cast<int64_t>(rc == 0);
      if ((tb < ta + eb) | (tc < ta + ec)) break;  // a second crossing in this slab: rare
      idx += sa;
      ta += da;
      --left;
    }
    // Step by step (forEachSegmentKey's loop on the linear index): the end cell's slab, and the
    // rest of a ray that left the slab loop early. Every cell but the end cell is marked.
    int64_t t[3], rem[3], stride[3];
    const int64_t delta[3] = {d.t_delta[0], d.t_delta[1], d.t_delta[2]};
    t[a] = ra == 0 ? kFixedFar : ta;
    t[b] = tb;
    t[c] = tc;
    rem[a] = ra;
    rem[b] = rb;
    rem[c] = rc;
    stride[a] = sa;
    stride[b] = sb;
    stride[c] = sc;
    while (left > 0) {
      __atomic_store_n(&s[idx], kMarkMiss, __ATOMIC_RELAXED);
      const int a01 = t[0] < t[1] ? 0 : 1;
      int dim = t[a01] < t[2] ? a01 : 2;
      if (rem[dim] == 0) dim = rem[0] ? 0 : (rem[1] ? 1 : 2);
      idx += stride[dim];
      t[dim] = --rem[dim] == 0 ? kFixedFar : t[dim] + delta[dim];
      --left;
    }
  }
}

// The one map update of a marked cell: a hit (kMarkHit set) wins over a miss.
void ScanIntegrator::applyMark(Block& block, int cell, uint8_t mark, ScanStats* st) {
  const LogOddsParams& lop = map_->logOddsParams();
  const bool hit = (mark & kMarkHit) != 0;
  map_->updateInBlock(block, cell, hit ? lop.hit : lop.miss);
  if (hit) {
    ++st->cells_occupied;
  } else {
    ++st->cells_free;
  }
  if (config_.record_changed_cells) changed_.push_back(keyOf(block.key, cell));
}

void ScanIntegrator::applyScratch(ScanStats* st) {
  // Walk the scratch box block by block; a block row of 8 cells is one aligned 8-byte word, so
  // empty rows are skipped with one load. Rows are zeroed as they are consumed, which leaves the
  // scratch clean for the next scan without a separate memset.
  uint8_t* s = scratch_.data();
  const int64_t sx = scratch_dims_[0];
  const int64_t sxy = scratch_dims_[0] * scratch_dims_[1];
  const int64_t nbx = scratch_dims_[0] / kBlockEdge, nby = scratch_dims_[1] / kBlockEdge,
                nbz = scratch_dims_[2] / kBlockEdge;
  for (int64_t bz = 0; bz < nbz; ++bz) {
    for (int64_t by = 0; by < nby; ++by) {
      for (int64_t bx = 0; bx < nbx; ++bx) {
        const int64_t base = bx * kBlockEdge + by * kBlockEdge * sx + bz * kBlockEdge * sxy;
        bool any = false;
        for (int z = 0; z < kBlockEdge && !any; ++z) {
          for (int y = 0; y < kBlockEdge; ++y) {
            uint64_t w;
            std::memcpy(&w, s + base + y * sx + z * sxy, sizeof(w));
            if (w != 0) {
              any = true;
              break;
            }
          }
        }
        if (!any) continue;
        const BlockKey bk{(scratch_min_.x >> kBlockBits) + static_cast<int32_t>(bx),
                          (scratch_min_.y >> kBlockBits) + static_cast<int32_t>(by),
                          (scratch_min_.z >> kBlockBits) + static_cast<int32_t>(bz)};
        Block& b = map_->getOrCreateBlock(bk);
        for (int z = 0; z < kBlockEdge; ++z) {
          for (int y = 0; y < kBlockEdge; ++y) {
            uint8_t* row = s + base + y * sx + z * sxy;
            uint64_t w;
            std::memcpy(&w, row, sizeof(w));
            if (w == 0) continue;
            for (int x = 0; x < kBlockEdge; ++x) {
              const uint8_t m = row[x];
              if (m == 0) continue;
              const int cell = x | (y << kBlockBits) | (z << (2 * kBlockBits));
              applyMark(b, cell, m, st);
            }
            std::memset(row, 0, kBlockEdge);
          }
        }
      }
    }
  }
}

}  // namespace csqmi::mapping
