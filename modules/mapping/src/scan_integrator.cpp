#include "csqmi/mapping/scan_integrator.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <unordered_map>
#include <utility>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"
#include "csqmi/internal/threads.hpp"

namespace csqmi::mapping {

namespace {
// Largest scratch box (cells, one byte each) kept dense; larger scans use a sparse scratch.
constexpr int64_t kMaxDenseScratchCells = int64_t{1} << 25;  // 32 MiB
constexpr uint8_t kMarkMiss = 1;
constexpr uint8_t kMarkHit = 2;
constexpr uint64_t kEmptySlot = ~uint64_t{0};
// Points per unit of parallel work: 75 chunks for a 640x480 scan, enough to balance two threads
// with dynamic scheduling, few enough that the per-chunk bookkeeping is negligible.
constexpr size_t kChunkPoints = 4096;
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
  // OpenMP crashes (segfault or abort) when asked for 10^5 threads.
  v.check(num_threads <= 256, "num_threads", "is implausibly large (> 256)");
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

unsigned ScanIntegrator::threadsFor(size_t count) const {
  // Below this many points a second thread costs more than it saves.
  constexpr size_t kMinPointsForThreads = 20000;
  if (count < kMinPointsForThreads) return 1;
  return internal::resolveThreads(config_.num_threads);
}

ScanStats ScanIntegrator::integrate(const float* points, size_t count, size_t stride_floats,
                                    const Pose& T_W_S) {
  changed_.clear();
  if (!isFinite(T_W_S)) throw InvalidArgument("scan pose T_W_S is not finite");
  {
    // A zero or scaled "rotation" used to be applied as is (a zero one put every point on the
    // sensor origin: one hit cell, no error). Same tolerance as core's SensorPose.
    const Eigen::Matrix3d& R = T_W_S.linear();
    const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (!(err < 1e-6) || !(R.determinant() > 0.0)) {
      std::ostringstream os;
      os << "scan pose T_W_S: rotation is not a proper rotation (|R^T R - I| = " << err
         << ", det = " << R.determinant() << ")";
      throw InvalidArgument(os.str());
    }
  }
  return integrateGeometry(geometry(T_W_S, points, stride_floats), count);
}

ScanStats ScanIntegrator::integrateWorld(const float* W_points, size_t count, size_t stride_floats,
                                         const Eigen::Vector3d& W_origin) {
  changed_.clear();
  if (!W_origin.allFinite()) throw InvalidArgument("scan origin is not finite");
  Pose T_W_S = Pose::Identity();
  T_W_S.translation() = W_origin;
  Geometry g = geometry(T_W_S, W_points, stride_floats);
  g.offset = Eigen::Vector3d::Zero();  // the points are world points already
  return integrateGeometry(g, count);
}

ScanStats ScanIntegrator::integrateGeometry(const Geometry& g, size_t count) {
  ScanStats st;
  st.points_in = count;
  const float* points = g.points;
  if (count > 0 && points == nullptr) throw InvalidArgument("scan: null point buffer");
  if (g.stride < 3) throw InvalidArgument("scan: point stride must be >= 3 floats");

  const Eigen::Vector3d origin = g.origin;
  VoxelKey key_origin;
  if (!map_->coordToKeyChecked(origin, &key_origin)) {
    std::ostringstream os;
    os << "sensor origin (" << origin.transpose() << ") is outside the map's key range";
    throw OutOfRange(os.str());
  }
  const unsigned threads = threadsFor(count);

  // Pass 1 (parallel over chunks of points): transform, filter and compute every key. Chunk c
  // writes its rays to rays_[c.begin, c.begin + c.rays), so no thread waits for another, and
  // nothing touches the map until every point is known to be valid: an out-of-range point leaves
  // the map unchanged. The map depends only on the SET of rays (marks are idempotent and the
  // scratch is applied in block order), so the result is the same for any number of threads.
  const size_t num_chunks = (count + kChunkPoints - 1) / kChunkPoints;
  if (chunks_.size() < num_chunks) chunks_.resize(num_chunks);
  rays_.ensure(count);  // grows once; never shrinks or zero-fills
  if (config_.discretize) {
    discretizePass(g, count, threads);
  } else {
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1)
    for (size_t c = 0; c < num_chunks; ++c) rayPass(g, c, count);
  }
  // The first bad point in input order, as a sequential loop would report it.
  size_t bad = std::numeric_limits<size_t>::max();
  Eigen::Vector3d bad_point = Eigen::Vector3d::Zero();
  for (size_t c = 0; c < num_chunks; ++c) {
    if (chunks_[c].first_bad < bad) {
      bad = chunks_[c].first_bad;
      bad_point = chunks_[c].bad_point;
    }
  }
  if (bad != std::numeric_limits<size_t>::max()) {
    throw OutOfRange(pointText(bad, bad_point) + " is outside the map's key range");
  }

  // Scratch box: block-aligned bounds of every key touched this scan.
  VoxelKey lo = key_origin, hi = key_origin;
  size_t num_rays = 0;
  for (size_t c = 0; c < num_chunks; ++c) {
    const Chunk& ch = chunks_[c];
    st += ch.stats;
    num_rays += ch.rays;
    if (ch.rays == 0) continue;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], ch.lo[a]);
      hi[a] = std::max(hi[a], ch.hi[a]);
    }
  }
  st.points_in = count;
  st.points_used = num_rays;
  if (num_rays == 0) return st;
  int64_t volume = 1;
  for (int a = 0; a < 3; ++a) {
    lo[a] = floorToBlock(lo[a]);
    const int64_t extent = static_cast<int64_t>(floorToBlock(hi[a])) + kBlockEdge - lo[a];
    scratch_dims_[a] = extent;
    volume *= extent;
  }
  scratch_min_ = lo;

  if (volume <= kMaxDenseScratchCells) {
    // Zero-filled only where it grows: applyScratch leaves every byte it reads at zero.
    if (static_cast<int64_t>(scratch_.size()) < volume) scratch_.resize(volume, 0);
    uint8_t* s = scratch_.data();
    const int64_t sx = scratch_dims_[0];
    const int64_t sxy = scratch_dims_[0] * scratch_dims_[1];
#pragma omp parallel num_threads(threads) if (threads > 1)
    {
#pragma omp for schedule(dynamic, 1)
      for (size_t c = 0; c < num_chunks; ++c) {
        markDense(origin, key_origin, chunks_[c].begin, chunks_[c].begin + chunks_[c].rays);
      }
      // Hits after every miss (the barrier above): a hit wins over a miss in the same scan. Each
      // hit stores the same value, so concurrent stores to one cell cannot lose anything.
#pragma omp for schedule(static)
      for (size_t c = 0; c < num_chunks; ++c) {
        const Ray* r = rays_.data() + chunks_[c].begin;
        for (size_t i = 0; i < chunks_[c].rays; ++i) {
          if (!r[i].hit) continue;
          const int32_t* k = r[i].key;
          __atomic_store_n(&s[(k[0] - lo.x) + (k[1] - lo.y) * sx + (k[2] - lo.z) * sxy],
                           static_cast<uint8_t>(kMarkMiss | kMarkHit), __ATOMIC_RELAXED);
        }
      }
    }
    applyScratch(&st);
  } else {
    // Sparse scratch for scans spanning a huge box (unlimited range, far points). Rays are
    // visited in input order (chunk by chunk), so the blocks are created in a fixed order.
    const double res = map_->resolution();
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
    for (size_t c = 0; c < num_chunks; ++c) {
      const Ray* rays = rays_.data() + chunks_[c].begin;
      for (size_t i = 0; i < chunks_[c].rays; ++i) {
        const Ray& r = rays[i];
        const VoxelKey key = r.voxelKey();
        forEachSegmentKey(origin, r.end, key_origin, key, res,
                          [&](const VoxelKey& k) { mark(k, kMarkMiss); });
        if (r.hit) mark(key, kMarkHit);
      }
    }
    for (auto& [packed, marks] : sparse) {
      const BlockKey bk = unpackBlockKey(packed);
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

ScanIntegrator::Geometry ScanIntegrator::geometry(const Pose& T_W_S, const float* points,
                                                  size_t stride_floats) const {
  Geometry g;
  g.points = points;
  g.stride = stride_floats;
  g.R = T_W_S.linear();
  g.origin = T_W_S.translation();
  g.offset = g.origin;
  g.res = map_->resolution();
  g.limited = config_.max_range_m > 0.0;
  g.max_range = config_.max_range_m;
  g.min_range_sq = config_.min_range_m * config_.min_range_m;
  g.max_range_sq = g.limited ? g.max_range * g.max_range : 0.0;
  return g;
}

// The ray of a point p (world frame; for discretize the centre of its cell), or false when it is
// nearer than min range (counted). Sets r.key; `*key_ok` false when the end is off the key range.
inline bool ScanIntegrator::makeRay(const Geometry& g, const Eigen::Vector3d& p, Ray* r,
                                    ScanStats* st, bool* key_ok) const {
  const Eigen::Vector3d d = p - g.origin;
  const double dist_sq = d.squaredNorm();
  if (dist_sq < g.min_range_sq) {
    ++st->dropped_min_range;
    return false;
  }
  r->hit = !(g.limited && dist_sq > g.max_range_sq);
  if (r->hit) {
    r->end = p;
  } else {
    r->end = g.origin + d * (g.max_range / std::sqrt(dist_sq));
    ++st->truncated_max_range;
  }
  VoxelKey k;
  *key_ok = map_->coordToKeyChecked(r->end, &k);
  r->key[0] = k.x;
  r->key[1] = k.y;
  r->key[2] = k.z;
  return true;
}

inline void ScanIntegrator::Chunk::reset(size_t first_point) {
  begin = first_point;
  rays = 0;
  stats = ScanStats();
  lo = VoxelKey(kKeyLimit, kKeyLimit, kKeyLimit);
  hi = VoxelKey(-kKeyLimit, -kKeyLimit, -kKeyLimit);
  first_bad = std::numeric_limits<size_t>::max();
}

inline void ScanIntegrator::Chunk::include(const VoxelKey& k) {
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::min(lo[a], k[a]);
    hi[a] = std::max(hi[a], k[a]);
  }
}

// One ray per point (default mode) for the points of chunk c.
void ScanIntegrator::rayPass(const Geometry& g, size_t c, size_t count) {
  Chunk& ch = chunks_[c];
  ch.reset(c * kChunkPoints);
  const size_t end = std::min(count, ch.begin + kChunkPoints);
  Ray* out = rays_.data() + ch.begin;
  for (size_t i = ch.begin; i < end; ++i) {
    const float* s = g.points + i * g.stride;
    if (!(std::isfinite(s[0]) && std::isfinite(s[1]) && std::isfinite(s[2]))) {
      ++ch.stats.dropped_nonfinite;
      continue;
    }
    const Eigen::Vector3d p = g.R * Eigen::Vector3d(s[0], s[1], s[2]) + g.offset;
    Ray& r = out[ch.rays];
    bool key_ok = true;
    if (!makeRay(g, p, &r, &ch.stats, &key_ok)) continue;
    if (!key_ok) {
      ch.first_bad = i;
      ch.bad_point = r.end;
      return;
    }
    ch.include(r.voxelKey());
    ++ch.rays;
  }
}

// The key of point i by the reference arithmetic (coordToKeyChecked(R * p + t)); false for a
// point outside the key range, which is recorded in the chunk.
bool ScanIntegrator::keyOne(const Geometry& g, Chunk& ch, size_t i) {
  const float* s = g.points + i * g.stride;
  if (!(std::isfinite(s[0]) && std::isfinite(s[1]) && std::isfinite(s[2]))) {
    ++ch.stats.dropped_nonfinite;
    point_keys_[i] = RawKey{kKeyLimit, kKeyLimit, kKeyLimit};  // never equal to a real key
    return true;
  }
  const Eigen::Vector3d p = g.R * Eigen::Vector3d(s[0], s[1], s[2]) + g.offset;
  VoxelKey k;
  if (!map_->coordToKeyChecked(p, &k)) {
    ch.first_bad = i;
    ch.bad_point = p;
    return false;
  }
  point_keys_[i] = RawKey{k.x, k.y, k.z};
  ch.include(k);
  return true;
}

// Keys of the points [ch.begin, end); false at the first point outside the key range. With
// SSE2 (part of the x86-64 baseline: no machine flags) two points per step; a pair with a
// non-finite or out-of-range point goes through keyOne. Bit-identical to keyOne: the same double
// operations in Eigen's order for a 3x3 times 3x1 product (rows 0 and 1: (r0 x + r1 y) + r2 z;
// row 2: r0 x + (r1 y + r2 z); then + t; checked against Eigen over 1.5 M random products, and by
// test_scan_integrator against Eigen's keys), and floor as fastFloor does (truncate, then minus
// one where the value is below its truncation; |v| < 2^20 here, so 32-bit truncation is exact).
bool ScanIntegrator::keyRange(const Geometry& g, Chunk& ch, size_t end) {
  size_t i = ch.begin;
#ifdef __SSE2__
  const Eigen::Matrix3d& R = g.R;
  const __m128d r00 = _mm_set1_pd(R(0, 0)), r01 = _mm_set1_pd(R(0, 1)), r02 = _mm_set1_pd(R(0, 2));
  const __m128d r10 = _mm_set1_pd(R(1, 0)), r11 = _mm_set1_pd(R(1, 1)), r12 = _mm_set1_pd(R(1, 2));
  const __m128d r20 = _mm_set1_pd(R(2, 0)), r21 = _mm_set1_pd(R(2, 1)), r22 = _mm_set1_pd(R(2, 2));
  const __m128d o0 = _mm_set1_pd(g.offset.x()), o1 = _mm_set1_pd(g.offset.y()),
                o2 = _mm_set1_pd(g.offset.z());
  const __m128d inv = _mm_set1_pd(1.0 / g.res);  // the map's inv_res_ (1 / resolution)
  const __m128d lim = _mm_set1_pd(static_cast<double>(kKeyLimit));
  const __m128d neg_lim = _mm_set1_pd(-static_cast<double>(kKeyLimit));
  auto finite = [](const float* s) {
    uint32_t b[3];
    std::memcpy(b, s, sizeof b);
    return ((b[0] & 0x7F800000u) != 0x7F800000u) & ((b[1] & 0x7F800000u) != 0x7F800000u) &
           ((b[2] & 0x7F800000u) != 0x7F800000u);
  };
  auto floorToInt = [](__m128d v) {
    const __m128i t = _mm_cvttpd_epi32(v);                                        // lanes 0, 1
    const __m128i below = _mm_castpd_si128(_mm_cmplt_pd(v, _mm_cvtepi32_pd(t)));  // 64-bit masks
    return _mm_add_epi32(t, _mm_shuffle_epi32(below, _MM_SHUFFLE(3, 3, 2, 0)));
  };
  auto inRange = [&](__m128d v) {
    return _mm_and_pd(_mm_cmpge_pd(v, neg_lim), _mm_cmplt_pd(v, lim));
  };
  for (; i + 1 < end; i += 2) {
    const float* s0 = g.points + i * g.stride;
    const float* s1 = s0 + g.stride;
    if (finite(s0) && finite(s1)) {
      const __m128d x = _mm_set_pd(s1[0], s0[0]), y = _mm_set_pd(s1[1], s0[1]),
                    z = _mm_set_pd(s1[2], s0[2]);
      const __m128d px = _mm_add_pd(
          _mm_add_pd(_mm_add_pd(_mm_mul_pd(r00, x), _mm_mul_pd(r01, y)), _mm_mul_pd(r02, z)), o0);
      const __m128d py = _mm_add_pd(
          _mm_add_pd(_mm_add_pd(_mm_mul_pd(r10, x), _mm_mul_pd(r11, y)), _mm_mul_pd(r12, z)), o1);
      const __m128d pz = _mm_add_pd(
          _mm_add_pd(_mm_mul_pd(r20, x), _mm_add_pd(_mm_mul_pd(r21, y), _mm_mul_pd(r22, z))), o2);
      const __m128d sx = _mm_mul_pd(px, inv), sy = _mm_mul_pd(py, inv), sz = _mm_mul_pd(pz, inv);
      const __m128d ok = _mm_and_pd(_mm_and_pd(inRange(sx), inRange(sy)), inRange(sz));
      if (_mm_movemask_pd(ok) == 3) {
        const __m128i kx = floorToInt(sx), ky = floorToInt(sy), kz = floorToInt(sz);
        const VoxelKey k0(_mm_cvtsi128_si32(kx), _mm_cvtsi128_si32(ky), _mm_cvtsi128_si32(kz));
        const VoxelKey k1(_mm_cvtsi128_si32(_mm_shuffle_epi32(kx, 1)),
                          _mm_cvtsi128_si32(_mm_shuffle_epi32(ky, 1)),
                          _mm_cvtsi128_si32(_mm_shuffle_epi32(kz, 1)));
        point_keys_[i] = RawKey{k0.x, k0.y, k0.z};
        point_keys_[i + 1] = RawKey{k1.x, k1.y, k1.z};
        ch.include(k0);
        ch.include(k1);
        continue;
      }
    }
    if (!keyOne(g, ch, i) || !keyOne(g, ch, i + 1)) return false;
  }
#endif
  for (; i < end; ++i) {
    if (!keyOne(g, ch, i)) return false;
  }
  return true;
}

// Discretize mode: one ray per distinct endpoint cell, to the cell's centre (OctoMap's
// computeDiscreteUpdate). Keys first (in parallel), then de-duplication: through a byte grid of
// per-scan stamps over the points' key box when that box is small (always, for depth cameras),
// else through a hash set in input order.
void ScanIntegrator::discretizePass(const Geometry& g, size_t count, unsigned threads) {
  const size_t num_chunks = (count + kChunkPoints - 1) / kChunkPoints;
  point_keys_.ensure(count);
  const VoxelKey invalid(kKeyLimit, kKeyLimit, kKeyLimit);  // never equal to a real key
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1)
  for (size_t c = 0; c < num_chunks; ++c) {
    Chunk& ch = chunks_[c];
    ch.reset(c * kChunkPoints);
    const size_t end = std::min(count, ch.begin + kChunkPoints);
    (void)keyRange(g, ch, end);  // a point outside the key range stops the chunk
  }
  // Box of the point keys (and the origin, so that it also holds every truncated end).
  VoxelKey lo, hi;
  if (!map_->coordToKeyChecked(g.origin, &lo)) return;  // checked by the caller
  hi = lo;
  for (size_t c = 0; c < num_chunks; ++c) {
    if (chunks_[c].first_bad != std::numeric_limits<size_t>::max()) return;  // caller throws
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], chunks_[c].lo[a]);
      hi[a] = std::max(hi[a], chunks_[c].hi[a]);
    }
  }
  int64_t dims[3], volume = 1;
  for (int a = 0; a < 3; ++a) {
    dims[a] = static_cast<int64_t>(hi[a]) - lo[a] + 1;
    volume *= dims[a];
  }
  const double res = g.res;
  auto rayOf = [&](Chunk& ch, size_t i, const VoxelKey& k) {
    Ray& r = rays_[ch.begin + ch.rays];
    bool key_ok = true;
    if (!makeRay(g, keyToCenter(k, res), &r, &ch.stats, &key_ok)) return true;
    if (!key_ok) {
      ch.first_bad = i;
      ch.bad_point = r.end;
      return false;
    }
    ++ch.rays;
    return true;
  };
  if (volume > kMaxDenseScratchCells) {
    // Hash set, input order (a huge box: far points with unlimited range).
    seen_.assign(std::max(seen_.size(), size_t{1} << 14), kEmptySlot);
    seen_size_ = 0;
    for (size_t c = 0; c < num_chunks; ++c) {
      Chunk& ch = chunks_[c];
      const size_t end = std::min(count, ch.begin + kChunkPoints);
      VoxelKey prev = invalid;
      for (size_t i = ch.begin; i < end; ++i) {
        const RawKey& rk = point_keys_[i];
        const VoxelKey k(rk.x, rk.y, rk.z);
        if (k == invalid || k == prev) continue;
        prev = k;
        bool inserted;
        insertDiscretized(k, &inserted);
        if (inserted && !rayOf(ch, i, k)) break;
      }
    }
  } else {
    // Stamp grid: cell i was seen this scan when seen_grid_[i] == the scan's stamp. Stamps of
    // earlier scans (whatever box they used) differ, so the grid is cleared only when the 8-bit
    // stamp wraps around, not per scan.
    if (static_cast<int64_t>(seen_grid_.size()) < volume) seen_grid_.resize(volume, 0);
    if (++seen_stamp_ == 0) {
      std::fill(seen_grid_.begin(), seen_grid_.end(), uint8_t{0});
      seen_stamp_ = 1;
    }
    const uint8_t stamp = seen_stamp_;
    uint8_t* grid = seen_grid_.data();
    const int64_t sx = dims[0], sxy = dims[0] * dims[1];
    const bool shared = threads > 1;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1)
    for (size_t c = 0; c < num_chunks; ++c) {
      Chunk& ch = chunks_[c];
      const size_t end = std::min(count, ch.begin + kChunkPoints);
      VoxelKey prev = invalid;
      for (size_t i = ch.begin; i < end; ++i) {
        const RawKey& rk = point_keys_[i];
        const VoxelKey k(rk.x, rk.y, rk.z);
        // Neighbouring pixels of an organized cloud often share a cell: skip the grid.
        if (k == invalid || k == prev) continue;
        prev = k;
        uint8_t* cell = grid + (k.x - lo.x) + (k.y - lo.y) * sx + (k.z - lo.z) * sxy;
        // Which thread's point claims a cell does not matter: the ray goes to the cell centre.
        const uint8_t before = shared ? __atomic_exchange_n(cell, stamp, __ATOMIC_RELAXED)
                                      : std::exchange(*cell, stamp);
        if (before == stamp) continue;
        if (!rayOf(ch, i, k)) break;
      }
      ch.lo = VoxelKey(kKeyLimit, kKeyLimit, kKeyLimit);
      ch.hi = VoxelKey(-kKeyLimit, -kKeyLimit, -kKeyLimit);
      for (size_t r = 0; r < ch.rays; ++r) ch.include(rays_[ch.begin + r].voxelKey());
    }
    return;
  }
  for (size_t c = 0; c < num_chunks; ++c) {
    Chunk& ch = chunks_[c];
    ch.lo = VoxelKey(kKeyLimit, kKeyLimit, kKeyLimit);
    ch.hi = VoxelKey(-kKeyLimit, -kKeyLimit, -kKeyLimit);
    for (size_t r = 0; r < ch.rays; ++r) ch.include(rays_[ch.begin + r].voxelKey());
  }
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

namespace {
// Marks one scratch byte as missed, storing only when it is not marked yet. All rays of a scan
// start at the same origin, so the cells near the sensor are walked by every ray: unconditional
// stores from two threads there keep moving the same cache lines between the cores (two threads
// took as long as one, at twice the CPU). A load of a line both cores only read is cheap.
inline void markMiss(uint8_t* cell) {
  if (__atomic_load_n(cell, __ATOMIC_RELAXED) == 0)
    __atomic_store_n(cell, kMarkMiss, __ATOMIC_RELAXED);
}
}  // namespace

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
    const detail::SegmentDda d = detail::setupSegment(origin, ray.end, ko, ray.voxelKey(), res);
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
    // Equal crossing spacings (an exact diagonal, e.g. from an origin on a cell corner to a cell
    // centre) allow two crossings of one axis per slab, at the slab's ends: such rays are walked
    // step by step below (the slab loop lost a cell on them; test_scan_integrator's 300-scan
    // discretize case found it).
    const bool equal_spacing = db == da || dc == da;
    for (; ra > 0 && !equal_spacing; --ra) {
      const int64_t mb = -static_cast<int64_t>(tb < ta + eb);
      const int64_t mc = -static_cast<int64_t>(tc < ta + ec);
      const int64_t mf = -static_cast<int64_t>(tb < tc);  // b crosses first; a tie goes to c
      const int64_t xb = sb & mb, xc = sc & mc;
      markMiss(&s[idx]);
      idx += (xb & mf) | (xc & ~mf);
      markMiss(&s[idx]);
      idx += (xc & mf) | (xb & ~mf);
      markMiss(&s[idx]);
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
      markMiss(&s[idx]);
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
