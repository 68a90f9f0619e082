#include "csqmi/mapping/scan_integrator.hpp"

#include <algorithm>
#include <cstring>
#include <sstream>
#include <unordered_map>

#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"

namespace csqmi::mapping {

namespace {
// Largest scratch box (cells, one byte each) kept dense; larger scans use a sparse scratch.
constexpr int64_t kMaxDenseScratchCells = int64_t{1} << 25;  // 32 MiB
constexpr uint8_t kMarkMiss = 1;
constexpr uint8_t kMarkHit = 2;

int32_t floorToBlock(int32_t v) { return (v >> kBlockBits) << kBlockBits; }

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

  // Discretisation set: open addressing over packed endpoint keys.
  size_t seen_mask = 0;
  if (config_.discretize) {
    size_t cap = 64;
    while (cap < 2 * count) cap <<= 1;
    seen_.assign(cap, ~uint64_t{0});
    seen_mask = cap - 1;
  }

  // Pass 1: transform, filter, and compute every key. Nothing touches the map until all points
  // are known to be valid, so an out-of-range point leaves the map unchanged.
  rays_.clear();
  rays_.reserve(count);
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
      const uint64_t packed = packKey(k);
      size_t h = static_cast<size_t>((packed * 0x9E3779B97F4A7C15ull) >> 17) & seen_mask;
      bool dup = false;
      while (seen_[h] != ~uint64_t{0}) {
        if (seen_[h] == packed) {
          dup = true;
          break;
        }
        h = (h + 1) & seen_mask;
      }
      if (dup) continue;
      seen_[h] = packed;
      p = keyToCenter(k, res);  // OctoMap's computeDiscreteUpdate: rays end at cell centres
    }
    const Eigen::Vector3d d = p - origin;
    const double dist = d.norm();
    if (dist < min_range) {
      ++st.dropped_min_range;
      continue;
    }
    Ray r;
    r.hit = !(limited && dist > max_range);
    r.end = r.hit ? p : Eigen::Vector3d(origin + d * (max_range / dist));
    if (!r.hit) ++st.truncated_max_range;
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
    uint8_t* s = scratch_.data();
    const int64_t sx = scratch_dims_[0];
    const int64_t sxy = scratch_dims_[0] * scratch_dims_[1];
    auto index = [&](const VoxelKey& k) {
      return (k.x - lo.x) + (k.y - lo.y) * sx + (k.z - lo.z) * sxy;
    };
    for (const Ray& r : rays_) {
      forEachSegmentKey(origin, r.end, key_origin, r.key, res,
                        [&](const VoxelKey& k) { s[index(k)] |= kMarkMiss; });
      if (r.hit) s[index(r.key)] |= kMarkHit;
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
    const LogOddsParams& lo_params = map_->logOddsParams();
    for (auto& [packed, marks] : sparse) {
      constexpr int64_t off = kKeyLimit >> kBlockBits;
      const BlockKey bk{static_cast<int32_t>(static_cast<int64_t>(packed & 0x3FFFF) - off),
                        static_cast<int32_t>(static_cast<int64_t>((packed >> 18) & 0x3FFFF) - off),
                        static_cast<int32_t>(static_cast<int64_t>((packed >> 36) & 0x3FFFF) - off)};
      Block& b = map_->getOrCreateBlock(bk);
      for (int c = 0; c < kBlockCells; ++c) {
        const uint8_t m = marks[c];
        if (m == 0) continue;
        const bool hit = (m & kMarkHit) != 0;
        map_->updateInBlock(b, c, hit ? lo_params.hit : lo_params.miss);
        if (hit)
          ++st.cells_occupied;
        else
          ++st.cells_free;
        if (config_.record_changed_cells) changed_.push_back(keyOf(bk, c));
      }
    }
  }
  return st;
}

size_t ScanIntegrator::applyScratch(ScanStats* st) {
  // Walk the scratch box block by block; a block row of 8 cells is one aligned 8-byte word, so
  // empty rows are skipped with one load. Rows are zeroed as they are consumed, which leaves the
  // scratch clean for the next scan without a separate memset.
  uint8_t* s = scratch_.data();
  const int64_t sx = scratch_dims_[0];
  const int64_t sxy = scratch_dims_[0] * scratch_dims_[1];
  const int64_t nbx = scratch_dims_[0] / kBlockEdge, nby = scratch_dims_[1] / kBlockEdge,
                nbz = scratch_dims_[2] / kBlockEdge;
  const LogOddsParams& lop = map_->logOddsParams();
  size_t updated = 0;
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
              const bool hit = (m & kMarkHit) != 0;
              map_->updateInBlock(b, cell, hit ? lop.hit : lop.miss);
              if (hit)
                ++st->cells_occupied;
              else
                ++st->cells_free;
              if (config_.record_changed_cells) changed_.push_back(keyOf(bk, cell));
              ++updated;
            }
            std::memset(row, 0, kBlockEdge);
          }
        }
      }
    }
  }
  return updated;
}

}  // namespace csqmi::mapping
