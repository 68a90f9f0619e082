#include "csqmi/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>

#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"
#include "csqmi/internal/constants.hpp"
#include "csqmi/internal/threads.hpp"
#include "csqmi/io/map_export.hpp"
#include "csqmi/io/pcd.hpp"
#include "csqmi/planning/collision.hpp"
#include "mesh_io.hpp"
#include "triangle_box.hpp"

namespace csqmi::sim {

using mapping::VoxelKey;

const char* toString(Truth t) {
  switch (t) {
    case Truth::kFree:
      return "free";
    case Truth::kOccupied:
      return "occupied";
    case Truth::kUnknown:
      return "unknown";
  }
  return "?";
}

void SurfaceWorldOptions::validate() const {
  Validator v("SurfaceWorldOptions");
  v.requireNonNegative(margin_m, "margin_m");
  v.check(max_cells > 0, "max_cells", "must be positive");
  v.throwIfInvalid();
}

namespace {

void requireResolution(double resolution_m, const std::string& where) {
  Validator v(where);
  v.requirePositive(resolution_m, "resolution_m");
  v.throwIfInvalid();
}

/// 64-bit hash of bytes: 8 bytes at a time, multiply-xorshift (not cryptographic; a cache key).
uint64_t hashBytes(const void* data, size_t n, uint64_t h) {
  const auto* p = static_cast<const uint8_t*>(data);
  constexpr uint64_t kMul = 0x9E3779B97F4A7C15ull;
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = (h ^ w) * kMul;
    h ^= h >> 29;
  }
  uint64_t tail = 0;
  std::memcpy(&tail, p + i, n - i);
  h = (h ^ tail ^ (static_cast<uint64_t>(n) << 56)) * kMul;
  return h ^ (h >> 32);
}

}  // namespace

Eigen::AlignedBox3d World::bounds() const {
  return {mapping::keyToMinCorner(min_key_, resolution_m_),
          mapping::keyToMinCorner(VoxelKey(max_key_.x + 1, max_key_.y + 1, max_key_.z + 1),
                                  resolution_m_)};
}

Truth World::truthAt(const Eigen::Vector3d& p) const {
  VoxelKey k;
  if (!mapping::coordToKeyChecked(p, 1.0 / resolution_m_, &k)) return Truth::kUnknown;
  return truth(k);
}

VoxelKey World::keyOfIndex(int64_t index) const {
  const int64_t nxy = dims_[0] * dims_[1];
  const int64_t z = index / nxy, rem = index % nxy;
  const int64_t y = rem / dims_[0], x = rem % dims_[0];
  return {static_cast<int32_t>(x + min_key_.x), static_cast<int32_t>(y + min_key_.y),
          static_cast<int32_t>(z + min_key_.z)};
}

World World::fromDense(double resolution_m, const VoxelKey& min_key,
                       const std::array<int64_t, 3>& dims, std::vector<uint8_t> cells,
                       bool unknown_inside, std::string source) {
  World w;
  w.resolution_m_ = resolution_m;
  w.min_key_ = min_key;
  w.dims_ = dims;
  w.max_key_ = VoxelKey(static_cast<int32_t>(min_key.x + dims[0] - 1),
                        static_cast<int32_t>(min_key.y + dims[1] - 1),
                        static_cast<int32_t>(min_key.z + dims[2] - 1));
  w.cells_ = std::move(cells);
  w.unknown_inside_ = unknown_inside;
  w.source_ = std::move(source);
  w.finish();
  return w;
}

void World::finish() {
  num_free_ = num_occupied_ = 0;
  for (uint8_t c : cells_) {
    num_free_ += c == static_cast<uint8_t>(Truth::kFree);
    num_occupied_ += c == static_cast<uint8_t>(Truth::kOccupied);
  }
  uint64_t h = 0xC5A1D00Dull;
  h = hashBytes(&resolution_m_, sizeof resolution_m_, h);
  const int32_t mk[3] = {min_key_.x, min_key_.y, min_key_.z};
  h = hashBytes(mk, sizeof mk, h);
  h = hashBytes(dims_.data(), sizeof(int64_t) * 3, h);
  content_hash_ = hashBytes(cells_.data(), cells_.size(), h);

  // The truth as an occupancy map at the clamped log-odds, written block by block.
  mapping::MapConfig mc;
  mc.resolution_m = resolution_m_;
  map_ = mapping::OccupancyMap(mc);
  const float lo_free = map_.logOddsParams().min, lo_occ = map_.logOddsParams().max;
  const mapping::BlockKey b0 = mapping::blockOf(min_key_), b1 = mapping::blockOf(max_key_);
  for (int32_t bz = b0.z; bz <= b1.z; ++bz)
    for (int32_t by = b0.y; by <= b1.y; ++by)
      for (int32_t bx = b0.x; bx <= b1.x; ++bx) {
        const mapping::BlockKey bk{bx, by, bz};
        // writeBlock counts the known cells and creates no block for an all-unknown one.
        map_.writeBlock(bk, [&](float* block) {
          for (int c = 0; c < mapping::kBlockCells; ++c) {
            const VoxelKey k = mapping::keyOf(bk, c);
            const int64_t i = indexOf(k);
            if (i < 0) continue;
            const uint8_t t = cells_[static_cast<size_t>(i)];
            if (t == static_cast<uint8_t>(Truth::kUnknown)) continue;
            block[c] = t == static_cast<uint8_t>(Truth::kOccupied) ? lo_occ : lo_free;
          }
        });
      }
}

void MapWorldOptions::validate() const {
  Validator v("MapWorldOptions");
  v.requireNonNegative(fill_unknown_gaps_m, "fill_unknown_gaps_m");
  v.check(fill_min_axes >= 1 && fill_min_axes <= 3, "fill_min_axes",
          "must lie in 1..3 (got " + std::to_string(fill_min_axes) + ")");
  v.throwIfInvalid();
}

namespace {
/// MapWorldOptions' gap filling on a dense grid; returns the number of cells filled.
size_t fillUnknownGaps(std::vector<uint8_t>* cells, const std::array<int64_t, 3>& dims, int max_run,
                       int min_axes) {
  if (max_run <= 0) return 0;
  const uint8_t kF = static_cast<uint8_t>(Truth::kFree), kU = static_cast<uint8_t>(Truth::kUnknown);
  const int64_t strides[3] = {1, dims[0], dims[0] * dims[1]};
  // Per cell, how many axes bound it in a short free-ended run (on the original truth).
  std::vector<uint8_t> bounded(cells->size(), 0);
  const std::vector<uint8_t>& orig = *cells;
  for (int a = 0; a < 3; ++a) {
    const int64_t n = dims[a], st = strides[a];
    const int o1 = (a + 1) % 3, o2 = (a + 2) % 3;
    for (int64_t u = 0; u < dims[o1]; ++u)
      for (int64_t w = 0; w < dims[o2]; ++w) {
        const int64_t base = u * strides[o1] + w * strides[o2];
        int64_t i = 0;
        while (i < n) {
          if (orig[static_cast<size_t>(base + i * st)] != kU) {
            ++i;
            continue;
          }
          int64_t j = i;
          while (j < n && orig[static_cast<size_t>(base + j * st)] == kU) ++j;
          // Run [i, j): both ends inside the grid and free.
          if (i > 0 && j < n && j - i <= max_run &&
              orig[static_cast<size_t>(base + (i - 1) * st)] == kF &&
              orig[static_cast<size_t>(base + j * st)] == kF) {
            for (int64_t k = i; k < j; ++k) ++bounded[static_cast<size_t>(base + k * st)];
          }
          i = j;
        }
      }
  }
  size_t filled = 0;
  for (size_t i = 0; i < bounded.size(); ++i) {
    if (bounded[i] >= min_axes) {
      (*cells)[i] = kF;
      ++filled;
    }
  }
  return filled;
}
}  // namespace

World World::fromMap(const mapping::OccupancyMap& map, const std::string& source,
                     const MapWorldOptions& options) {
  options.validate();
  VoxelKey lo, hi;
  if (!map.knownBounds(&lo, &hi)) {
    throw InvalidArgument(source + ": the map has no known cell, so there is no world in it");
  }
  const std::array<int64_t, 3> dims{int64_t{hi.x} - lo.x + 1, int64_t{hi.y} - lo.y + 1,
                                    int64_t{hi.z} - lo.z + 1};
  const uint64_t total = static_cast<uint64_t>(dims[0] * dims[1] * dims[2]);
  if (total > (uint64_t{1} << 31)) {
    throw OutOfRange(source + ": the known cells span " + std::to_string(total) +
                     " grid cells (limit 2^31)");
  }
  std::vector<uint8_t> cells(total, static_cast<uint8_t>(Truth::kUnknown));
  const float thr = map.logOddsParams().occupied;
  map.forEachKnown([&](const VoxelKey& k, float v) {
    const int64_t i = (k.x - lo.x) + dims[0] * ((k.y - lo.y) + dims[1] * int64_t{k.z - lo.z});
    cells[static_cast<size_t>(i)] = static_cast<uint8_t>(v > thr ? Truth::kOccupied : Truth::kFree);
  });
  const int max_run = static_cast<int>(
      std::min(64.0, std::floor(options.fill_unknown_gaps_m / map.resolution() + 1e-9)));
  const size_t filled = fillUnknownGaps(&cells, dims, max_run, options.fill_min_axes);
  World w = fromDense(map.resolution(), lo, dims, std::move(cells), true, source);
  w.num_filled_ = filled;
  return w;
}

World World::fromBt(const std::string& path, const MapWorldOptions& options) {
  const mapping::OccupancyMap map = io::importBt(path);
  return fromMap(map, "octomap:" + path, options);
}

World World::fromOccupiedCells(const std::vector<VoxelKey>& occupied, double resolution_m,
                               const SurfaceWorldOptions& options, const std::string& source) {
  requireResolution(resolution_m, "World::fromOccupiedCells (" + source + ")");
  options.validate();
  if (occupied.empty()) {
    throw InvalidArgument(source + ": no occupied cell, so there is no world in it");
  }
  VoxelKey lo = occupied.front(), hi = occupied.front();
  for (const VoxelKey& k : occupied) {
    if (!mapping::isValidKey(k)) {
      throw OutOfRange(source + ": cell (" + std::to_string(k.x) + ", " + std::to_string(k.y) +
                       ", " + std::to_string(k.z) + ") is outside the key range");
    }
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], k[a]);
      hi[a] = std::max(hi[a], k[a]);
    }
  }
  // Margin in whole cells (a hair below an integer counts as that integer).
  const int64_t m = static_cast<int64_t>(std::ceil(options.margin_m / resolution_m - 1e-9));
  std::array<int64_t, 3> dims{};
  VoxelKey min_key;
  for (int a = 0; a < 3; ++a) {
    const int64_t l = int64_t{lo[a]} - m, h = int64_t{hi[a]} + m;
    if (l < -mapping::kKeyLimit || h >= mapping::kKeyLimit) {
      throw OutOfRange(source + ": the world's bounds with margin leave the key range");
    }
    min_key[a] = static_cast<int32_t>(l);
    dims[a] = h - l + 1;
  }
  const double total = static_cast<double>(dims[0]) * dims[1] * dims[2];
  if (total > static_cast<double>(options.max_cells)) {
    throw OutOfRange(source + ": the world's grid would hold " +
                     std::to_string(static_cast<uint64_t>(total)) + " cells (limit max_cells = " +
                     std::to_string(options.max_cells) + "; coarser resolution?)");
  }
  std::vector<uint8_t> cells(static_cast<size_t>(total), static_cast<uint8_t>(Truth::kFree));
  for (const VoxelKey& k : occupied) {
    const int64_t i =
        (k.x - min_key.x) + dims[0] * ((k.y - min_key.y) + dims[1] * int64_t{k.z - min_key.z});
    cells[static_cast<size_t>(i)] = static_cast<uint8_t>(Truth::kOccupied);
  }
  return fromDense(resolution_m, min_key, dims, std::move(cells), false, source);
}

World World::fromVoxelPcd(const std::string& path, double resolution_m,
                          const SurfaceWorldOptions& options) {
  requireResolution(resolution_m, "World::fromVoxelPcd (" + path + ")");
  const io::PcdCloud cloud = io::readPcd(path);
  std::vector<VoxelKey> keys;
  keys.reserve(cloud.points.size());
  const double inv = 1.0 / resolution_m;
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite()) continue;
    VoxelKey k;
    if (!mapping::coordToKeyChecked(p.cast<double>(), inv, &k)) {
      throw OutOfRange(path + ": point " + std::to_string(i) + " lies outside the key range");
    }
    keys.push_back(k);
  }
  if (keys.empty()) throw InvalidArgument(path + ": the voxel PCD has no finite point");
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return fromOccupiedCells(keys, resolution_m, options, "pcd:" + path);
}

namespace {
std::vector<VoxelKey> voxelizeTriangles(const std::vector<Eigen::Vector3d>& vertices,
                                        const std::vector<std::array<uint32_t, 3>>& triangles,
                                        double resolution_m, const std::string& source) {
  std::vector<VoxelKey> keys;
  const double inv = 1.0 / resolution_m;
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * resolution_m);
  for (const auto& t : triangles) {
    const Eigen::Vector3d& a = vertices[t[0]];
    const Eigen::Vector3d& b = vertices[t[1]];
    const Eigen::Vector3d& c = vertices[t[2]];
    const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    VoxelKey klo, khi;
    if (!mapping::coordToKeyChecked(lo, inv, &klo) || !mapping::coordToKeyChecked(hi, inv, &khi)) {
      throw OutOfRange(source + ": a triangle lies outside the key range");
    }
    // One cell more on every side: a triangle exactly on a cell face also touches the closed
    // cube on the other side of it, whatever the rounding of coordToKey.
    for (int ax = 0; ax < 3; ++ax) {
      klo[ax] = std::max(klo[ax] - 1, -mapping::kKeyLimit);
      khi[ax] = std::min(khi[ax] + 1, mapping::kKeyLimit - 1);
    }
    for (int32_t z = klo.z; z <= khi.z; ++z)
      for (int32_t y = klo.y; y <= khi.y; ++y)
        for (int32_t x = klo.x; x <= khi.x; ++x) {
          const VoxelKey k(x, y, z);
          const Eigen::Vector3d centre = mapping::keyToCenter(k, resolution_m);
          if (detail::triangleBoxOverlap(centre, half, a, b, c)) keys.push_back(k);
        }
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}
}  // namespace

World World::fromMesh(const std::string& path, double resolution_m,
                      const SurfaceWorldOptions& options) {
  requireResolution(resolution_m, "World::fromMesh (" + path + ")");
  options.validate();
  const std::string ext = detail::lowerExtension(path);
  if (ext != ".stl" && ext != ".ply" && ext != ".obj") {
    throw InvalidArgument(path + ": unknown mesh extension '" + ext + "' (use .stl, .ply or .obj)");
  }
  // Our own readers (mesh_io.hpp), not PCL's: libpcl_io would bring VTK and ~60 more shared
  // libraries into every process using csqmi::sim. They guarantee finite vertices and indices
  // in range.
  detail::TriangleMesh mesh = detail::readMeshFile(path);
  const std::vector<Eigen::Vector3d>& vertices = mesh.vertices;
  std::vector<std::array<uint32_t, 3>>& triangles = mesh.triangles;
  // Degenerate (zero-area) triangles are no surface.
  triangles.erase(std::remove_if(triangles.begin(), triangles.end(),
                                 [&](const std::array<uint32_t, 3>& t) {
                                   const Eigen::Vector3d &a = vertices[t[0]], &b = vertices[t[1]],
                                                         &c = vertices[t[2]];
                                   return !((b - a).cross(c - a).squaredNorm() > 0.0);
                                 }),
                  triangles.end());
  if (triangles.empty()) throw ParseError(path, 0, "the mesh holds no non-degenerate triangle");
  // The grid spans at least the cells of these vertices (each lies on a kept triangle, so its
  // cell is occupied) plus the margin: refuse a grid over max_cells before voxelising, whose
  // cost grows with the triangles' extent (a 3 km triangle would take minutes, then be refused).
  {
    const double inv = 1.0 / resolution_m;
    VoxelKey lo, hi;
    bool first = true;
    for (const auto& t : triangles)
      for (const uint32_t i : t) {
        VoxelKey k;
        if (!mapping::coordToKeyChecked(vertices[i], inv, &k)) {
          throw OutOfRange("mesh:" + path + ": a triangle lies outside the key range");
        }
        for (int a = 0; a < 3; ++a) {
          lo[a] = first ? k[a] : std::min(lo[a], k[a]);
          hi[a] = first ? k[a] : std::max(hi[a], k[a]);
        }
        first = false;
      }
    const double m = std::ceil(options.margin_m / resolution_m - 1e-9);
    double total = 1.0;
    for (int a = 0; a < 3; ++a) total *= static_cast<double>(hi[a]) - lo[a] + 1.0 + 2.0 * m;
    if (total > static_cast<double>(options.max_cells)) {
      throw OutOfRange("mesh:" + path + ": the world's grid would hold at least " +
                       std::to_string(static_cast<uint64_t>(total)) + " cells (limit max_cells = " +
                       std::to_string(options.max_cells) + "; coarser resolution?)");
    }
  }
  const std::vector<VoxelKey> keys =
      voxelizeTriangles(vertices, triangles, resolution_m, "mesh:" + path);
  return fromOccupiedCells(keys, resolution_m, options, "mesh:" + path);
}

World World::load(const std::string& path, double resolution_m, const SurfaceWorldOptions& surface,
                  const MapWorldOptions& map) {
  const std::string ext = detail::lowerExtension(path);
  if (ext == ".bt" || ext == ".ot") return fromBt(path, map);
  if (ext == ".pcd") return fromVoxelPcd(path, resolution_m, surface);
  if (ext == ".stl" || ext == ".ply" || ext == ".obj") return fromMesh(path, resolution_m, surface);
  throw InvalidArgument(path + ": unknown world format '" + ext +
                        "' (use .bt / .ot, a voxel .pcd, or a .stl / .ply / .obj mesh)");
}

std::optional<double> World::castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                     double max_range_m) const {
  const std::optional<RayHit> h = castRayDetail(origin, dir, max_range_m);
  if (!h) return std::nullopt;
  return h->t_enter_m;
}

std::optional<RayHit> World::castRayDetail(const Eigen::Vector3d& origin,
                                           const Eigen::Vector3d& dir, double max_range_m) const {
  // A direction that is not unit length would scale every distance by 1 / |dir|, and a NaN range
  // would answer "no hit": both silent wrong answers (docs/api_edges.md).
  if (!origin.allFinite()) throw InvalidArgument("World::castRay: origin is not finite");
  if (!dir.allFinite() || !(std::abs(dir.norm() - 1.0) <= 1e-6)) {
    throw InvalidArgument("World::castRay: dir must be a finite unit vector (|dir| = " +
                          std::to_string(dir.norm()) + ")");
  }
  if (std::isnan(max_range_m)) throw InvalidArgument("World::castRay: max_range_m is NaN");
  return walkRay(origin, dir, max_range_m, [](int64_t, double, double) {});
}

// ---- ReachablePoses ----

void PoseGridConfig::validate() const {
  Validator v("PoseGridConfig");
  v.requirePositive(spacing_m, "spacing_m");
  v.requireFinite(ground_base_z_m, "ground_base_z_m");
  v.requirePositive(altitude_step_m, "altitude_step_m");
  // OpenMP crashes when asked for 10^5 threads (the limit of the other configs).
  v.check(num_threads <= 256, "num_threads", "is implausibly large (> 256)");
  v.throwIfInvalid();
}

namespace {

struct UnionFind {
  std::vector<int64_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int64_t find(int64_t x) {
    while (parent[static_cast<size_t>(x)] != x) {
      parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
      x = parent[static_cast<size_t>(x)];
    }
    return x;
  }
  void unite(int64_t a, int64_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent[static_cast<size_t>(a)] = b;  // the smaller index is the root
  }
};
}  // namespace

ReachablePoses::ReachablePoses(const World& world, const planning::RobotModel& robot,
                               const PoseGridConfig& config)
    : world_(&world), robot_(robot), config_(config) {
  robot_.validate();
  config_.validate();
  const double s = config_.spacing_m;
  if (robot_.kind == planning::RobotKind::kGround) {
    levels_z_.push_back(config_.ground_base_z_m);
  } else {
    for (int k = 0;; ++k) {
      const double z = robot_.min_altitude_m + k * config_.altitude_step_m;
      if (z > robot_.max_altitude_m + 1e-9) break;
      levels_z_.push_back(z);
    }
  }
  const Eigen::AlignedBox3d b = world.bounds();
  i0_ = static_cast<int64_t>(std::ceil(b.min().x() / s - 0.5));
  j0_ = static_cast<int64_t>(std::ceil(b.min().y() / s - 0.5));
  ni_ = std::max<int64_t>(0, static_cast<int64_t>(std::floor(b.max().x() / s - 0.5)) - i0_ + 1);
  nj_ = std::max<int64_t>(0, static_cast<int64_t>(std::floor(b.max().y() / s - 0.5)) - j0_ + 1);
  const int64_t nl = static_cast<int64_t>(levels_z_.size());
  const int64_t n = ni_ * nj_ * nl;
  const auto poseOf = [&](int64_t idx) {
    const int64_t i = idx % ni_, j = (idx / ni_) % nj_, l = idx / (ni_ * nj_);
    return RobotPose((i0_ + i + 0.5) * s, (j0_ + j + 0.5) * s, levels_z_[static_cast<size_t>(l)],
                     0.0);
  };
  const planning::CollisionChecker checker(world.map(), robot_);
  std::vector<uint8_t> valid(static_cast<size_t>(n), 0);
  std::vector<uint8_t> edges(static_cast<size_t>(n), 0);  // bit 0: +i, 1: +j, 2: +level
  const unsigned threads = internal::resolveThreads(config_.num_threads);
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
  for (int64_t idx = 0; idx < n; ++idx) {
    const RobotPose p = poseOf(idx);
    // The sensor must sit in a free cell; then the body must be collision-free.
    if (world.truthAt(robot_.sensorPose(p).position()) != Truth::kFree) continue;
    valid[static_cast<size_t>(idx)] = checker.isValid(p) ? 1 : 0;
  }
  const int64_t step[3] = {1, ni_, ni_ * nj_};
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
  for (int64_t idx = 0; idx < n; ++idx) {
    if (!valid[static_cast<size_t>(idx)]) continue;
    const int64_t i = idx % ni_, j = (idx / ni_) % nj_, l = idx / (ni_ * nj_);
    const bool has[3] = {i + 1 < ni_, j + 1 < nj_, l + 1 < nl};
    uint8_t e = 0;
    for (int a = 0; a < 3; ++a) {
      if (!has[a] || !valid[static_cast<size_t>(idx + step[a])]) continue;
      if (checker.isMotionValid(poseOf(idx), poseOf(idx + step[a]))) e |= uint8_t(1u << a);
    }
    edges[static_cast<size_t>(idx)] = e;
  }
  UnionFind uf(static_cast<size_t>(n));
  for (int64_t idx = 0; idx < n; ++idx)
    for (int a = 0; a < 3; ++a)
      if (edges[static_cast<size_t>(idx)] & (1u << a)) uf.unite(idx, idx + step[a]);
  std::vector<int64_t> count(static_cast<size_t>(n), 0);
  int64_t best_root = -1, best_count = 0;
  for (int64_t idx = 0; idx < n; ++idx) {
    if (!valid[static_cast<size_t>(idx)]) continue;
    const int64_t r = uf.find(idx);
    const int64_t c = ++count[static_cast<size_t>(r)];
    // Largest component; ties go to the one whose root (smallest index) comes first.
    if (c > best_count || (c == best_count && r < best_root)) {
      best_count = c;
      best_root = r;
    }
  }
  member_.assign(static_cast<size_t>(n), 0);
  for (int64_t idx = 0; idx < n; ++idx) {
    if (!valid[static_cast<size_t>(idx)]) continue;
    const std::array<int32_t, 3> li{static_cast<int32_t>(i0_ + idx % ni_),
                                    static_cast<int32_t>(j0_ + (idx / ni_) % nj_),
                                    static_cast<int32_t>(idx / (ni_ * nj_))};
    valid_poses_.push_back(poseOf(idx));
    valid_lattice_.push_back(li);
    if (uf.find(idx) != best_root) continue;
    member_[static_cast<size_t>(idx)] = 1;
    poses_.push_back(poseOf(idx));
    lattice_.push_back(li);
  }
}

bool ReachablePoses::contains(const RobotPose& pose) const {
  if (!pose.isFinite() || ni_ == 0 || nj_ == 0) return false;
  const double s = config_.spacing_m;
  const int64_t i = static_cast<int64_t>(std::llround(pose.x / s - 0.5)) - i0_;
  const int64_t j = static_cast<int64_t>(std::llround(pose.y / s - 0.5)) - j0_;
  if (i < 0 || j < 0 || i >= ni_ || j >= nj_) return false;
  size_t l = 0;
  for (size_t k = 1; k < levels_z_.size(); ++k)
    if (std::abs(levels_z_[k] - pose.z) < std::abs(levels_z_[l] - pose.z)) l = k;
  return member_[static_cast<size_t>(i + ni_ * (j + nj_ * static_cast<int64_t>(l)))] != 0;
}

std::optional<RobotPose> ReachablePoses::mostOpen(double half_width_m) const {
  if (poses_.empty()) return std::nullopt;
  const double r = world_->resolution();
  double best = -1.0;
  size_t best_i = 0;
  for (size_t n = 0; n < poses_.size(); ++n) {
    const Eigen::Vector3d c = robot_.sensorPose(poses_[n]).position();
    int good = 0, total = 0;
    // The free-start rule: free cells in a square around the sensor, at its height.
    for (double dx = -half_width_m; dx <= half_width_m + 1e-9; dx += r)
      for (double dy = -half_width_m; dy <= half_width_m + 1e-9; dy += r) {
        ++total;
        good += world_->truthAt(c + Eigen::Vector3d(dx, dy, 0.0)) == Truth::kFree;
      }
    const double f = static_cast<double>(good) / total;
    if (f > best) {
      best = f;
      best_i = n;
    }
  }
  return poses_[best_i];
}

std::optional<RobotPose> ReachablePoses::randomStart(uint64_t seed) const {
  if (poses_.empty()) return std::nullopt;
  // Mixed so that neighbouring seeds give unrelated streams.
  std::mt19937_64 gen(seed * 0x9E3779B97F4A7C15ull + 0x5EEDull);
  const planning::CollisionChecker checker(world_->map(), robot_);
  std::uniform_int_distribution<size_t> pick(0, poses_.size() - 1);
  std::uniform_real_distribution<double> yaw(-internal::kPi, internal::kPi);
  for (int attempt = 0; attempt < 64; ++attempt) {
    RobotPose p = poses_[pick(gen)];
    p.yaw_rad = yaw(gen);
    if (checker.isValid(p)) return p;
  }
  return poses_[pick(gen)];  // yaw 0: valid by construction
}

}  // namespace csqmi::sim
