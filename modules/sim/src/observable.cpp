#include "csqmi/sim/observable.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "csqmi/core/atomic_file.hpp"
#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"
#include "csqmi/io/pcd.hpp"
#include "csqmi/planning/collision.hpp"

#include "csqmi/internal/byte_order.hpp"
#include "csqmi/internal/constants.hpp"
#include "csqmi/internal/threads.hpp"

namespace csqmi::sim {

using mapping::VoxelKey;

namespace {

/// Bumped whenever the mask's rules or the file layout change (old cache files then miss).
constexpr uint32_t kMaskVersion = 1;
constexpr char kMagic[8] = {'C', 'S', 'Q', 'M', 'I', 'O', 'B', 'S'};

int threadIndex() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

/// Stride of the mask grid in lattice steps; 0 when grid_spacing_m is not an integer multiple.
int64_t gridStride(const ObservableConfig& c) {
  const double k = c.grid_spacing_m / c.grid.spacing_m;
  const double r = std::round(k);
  return r >= 1.0 && std::abs(k - r) < 1e-6 ? static_cast<int64_t>(r) : 0;
}

/// Marks, in `seen`, the cells the rays of one optical pose make observable (file comment of
/// observable.hpp): free cells passed, the occupied cell stopped at; nothing for a ray whose
/// sensed range is below min range; for a ray without a hit, its free cells when the sensor
/// reports far points (an integrator then clears them), none when it reports NaN.
void markPose(const World& world, const std::vector<Eigen::Vector3d>& rays_C,
              const SensorConfig& sc, const Pose& T_W_C, std::vector<uint8_t>* seen,
              std::vector<int64_t>* near) {
  uint8_t* s = seen->data();
  const Eigen::Matrix3d R = T_W_C.linear();
  const Eigen::Vector3d origin = T_W_C.translation();
  const double min_r = sc.min_range_m, max_r = sc.max_range_m, res = world.resolution();
  for (const Eigen::Vector3d& d_C : rays_C) {
    near->clear();
    bool flushed = false;
    // Cells entered below min range wait in `near` until the ray's range is known.
    const auto flush = [&] {
      for (int64_t i : *near) s[i] = 1;
      near->clear();
      flushed = true;
    };
    const std::optional<RayHit> h =
        world.walkRay(origin, R * d_C, max_r, [&](int64_t idx, double t_enter, double) {
          if (flushed) {
            s[idx] = 1;
          } else if (t_enter >= min_r) {
            flush();
            s[idx] = 1;
          } else {
            near->push_back(idx);
          }
        });
    if (!h) {
      if (sc.no_return_as_far_point) flush();
      continue;
    }
    const double r = h->t_enter_m + 0.5 * std::min(res, h->t_exit_m - h->t_enter_m);
    if (r >= max_r) {  // sensedRange: no return
      if (sc.no_return_as_far_point) flush();
      continue;
    }
    if (r < min_r) continue;  // the camera returns NaN: nothing is integrated
    flush();
    if (h->truth == Truth::kOccupied) {
      const int64_t i = world.indexOf(h->key);
      if (i >= 0) s[i] = 1;
    }
  }
}

ObservableMask maskFromOpticalPoses(const World& world, const SensorConfig& sensor,
                                    const std::vector<Pose>& poses, unsigned num_threads,
                                    uint64_t* rays) {
  const SimulatedDepthSensor cam(sensor);
  const std::vector<Eigen::Vector3d>& rays_C = cam.opticalRays();
  const size_t n_cells = world.cells().size();
  const unsigned threads = std::max(
      1u, std::min(internal::resolveThreads(num_threads), static_cast<unsigned>(poses.size())));
  std::vector<std::vector<uint8_t>> seen(threads);
  const int64_t n = static_cast<int64_t>(poses.size());
#pragma omp parallel num_threads(threads)
  {
    std::vector<uint8_t>& mine = seen[static_cast<size_t>(threadIndex())];
    mine.assign(n_cells, 0);
    std::vector<int64_t> near;
    near.reserve(256);
#pragma omp for schedule(dynamic, 1)
    for (int64_t p = 0; p < n; ++p) {
      markPose(world, rays_C, sensor, poses[static_cast<size_t>(p)], &mine, &near);
    }
  }
  // The union does not depend on which thread cast which pose.
  std::vector<uint8_t>& all = seen[0];
  if (all.size() != n_cells) all.assign(n_cells, 0);
  for (unsigned t = 1; t < threads; ++t) {
    if (seen[t].size() != n_cells) continue;
    for (size_t i = 0; i < n_cells; ++i) all[i] |= seen[t][i];
  }
  ObservableMask mask;
  mask.resolution_m = world.resolution();
  mask.num_poses = poses.size();
  const std::vector<uint8_t>& truth = world.cells();
  // Flat index order (x fastest, then y, then z) is packed-key order (x in the low bits).
  for (size_t i = 0; i < n_cells; ++i) {
    if (!all[i]) continue;
    mask.cells.push_back(mapping::packKey(world.keyOfIndex(static_cast<int64_t>(i))));
    mask.occupied.push_back(truth[i] == static_cast<uint8_t>(Truth::kOccupied) ? 1 : 0);
  }
  if (rays) *rays = static_cast<uint64_t>(poses.size()) * rays_C.size();
  return mask;
}

// ---- hashing and the file format ----

struct Hasher {
  uint64_t h = 0x0B5E7AB1Eull;
  void bytes(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    for (size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 0x100000001B3ull;  // FNV-1a
    }
  }
  template <class T>
  void add(const T& v) {
    bytes(&v, sizeof v);
  }
};

uint64_t checksum(const std::string& data) {
  Hasher h;
  h.bytes(data.data(), data.size());
  return h.h;
}

void putVarint(std::string* out, uint64_t v) {
  while (v >= 0x80) {
    out->push_back(static_cast<char>((v & 0x7F) | 0x80));
    v >>= 7;
  }
  out->push_back(static_cast<char>(v));
}

class Reader {
 public:
  Reader(const std::string& path, const std::string& data) : path_(path), d_(data) {}
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    const T v = internal::loadLe<T>(d_.data() + pos_);
    pos_ += sizeof v;
    return v;
  }
  void skip(size_t n, const char* what) {
    need(n, what);
    pos_ += n;
  }
  uint64_t varint(const char* what) {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      need(1, what);
      const uint8_t b = static_cast<uint8_t>(d_[pos_++]);
      v |= static_cast<uint64_t>(b & 0x7F) << shift;
      if (!(b & 0x80)) return v;
    }
    fail(std::string("an over-long varint in ") + what);
  }
  void need(size_t n, const char* what) const {
    if (d_.size() - pos_ < n) fail(std::string("the file ends inside ") + what);
  }
  [[noreturn]] void fail(const std::string& problem) const {
    throw ParseError(path_, 0, "byte offset " + std::to_string(pos_) + ": " + problem);
  }
  [[nodiscard]] size_t pos() const { return pos_; }
  [[nodiscard]] size_t remaining() const { return d_.size() - pos_; }

 private:
  const std::string& path_;
  const std::string& d_;
  size_t pos_ = 0;
};

}  // namespace

void ObservableConfig::validate() const {
  grid.validate();
  Validator v("ObservableConfig");
  v.requirePositive(grid_spacing_m, "grid_spacing_m");
  if (std::isfinite(grid_spacing_m) && grid_spacing_m > 0.0 && std::isfinite(grid.spacing_m) &&
      grid.spacing_m > 0.0) {
    v.check(
        gridStride(*this) > 0, "grid_spacing_m",
        "must be an integer multiple of grid.spacing_m (" + std::to_string(grid.spacing_m) + ")");
  }
  v.check(yaw_count >= 1 && yaw_count <= 360, "yaw_count", "must lie in 1..360");
  // OpenMP crashes (segfault or abort) when asked for 10^5 threads.
  v.check(num_threads <= 256, "num_threads", "is implausibly large (> 256)");
  v.throwIfInvalid();
}

size_t ObservableMask::numOccupied() const {
  return static_cast<size_t>(std::count(occupied.begin(), occupied.end(), uint8_t{1}));
}

bool ObservableMask::contains(const VoxelKey& k) const {
  if (!mapping::isValidKey(k)) return false;
  return std::binary_search(cells.begin(), cells.end(), mapping::packKey(k));
}

ObservableMask ObservableMask::atResolution(double resolution) const {
  Validator v("ObservableMask::atResolution");
  v.requirePositive(resolution, "resolution_m");
  v.throwIfInvalid();
  std::vector<std::pair<uint64_t, uint8_t>> out;
  out.reserve(cells.size());
  const double inv = 1.0 / resolution;
  for (size_t i = 0; i < cells.size(); ++i) {
    VoxelKey k;
    if (!mapping::coordToKeyChecked(
            mapping::keyToCenter(mapping::unpackKey(cells[i]), resolution_m), inv, &k)) {
      continue;
    }
    out.emplace_back(mapping::packKey(k), occupied[i]);
  }
  std::sort(out.begin(), out.end());
  ObservableMask m;
  m.resolution_m = resolution;
  m.cache_key = cache_key;
  m.num_poses = num_poses;
  for (const auto& [key, occ] : out) {
    if (!m.cells.empty() && m.cells.back() == key) {
      m.occupied.back() = static_cast<uint8_t>(m.occupied.back() | occ);
    } else {
      m.cells.push_back(key);
      m.occupied.push_back(occ);
    }
  }
  return m;
}

std::vector<RobotPose> observablePoses(const ReachablePoses& reachable,
                                       const ObservableConfig& config) {
  config.validate();
  const int64_t k = gridStride(config);
  const std::vector<RobotPose>& base =
      config.reachable_only ? reachable.poses() : reachable.validPoses();
  const std::vector<std::array<int32_t, 3>>& lattice =
      config.reachable_only ? reachable.latticeIndices() : reachable.validLatticeIndices();
  const planning::CollisionChecker checker(reachable.world().map(), reachable.robot());
  const auto onGrid = [k](int32_t i) { return ((int64_t{i} % k) + k) % k == 0; };
  std::vector<RobotPose> out;
  for (size_t n = 0; n < base.size(); ++n) {
    if (!onGrid(lattice[n][0]) || !onGrid(lattice[n][1])) continue;
    for (int y = 0; y < config.yaw_count; ++y) {
      RobotPose p = base[n];
      p.yaw_rad = wrapAngle(2.0 * internal::kPi * y / config.yaw_count);
      // Yaw 0 was checked with the lattice; other headings matter for a box body.
      if (y != 0 && !checker.isValid(p)) continue;
      out.push_back(p);
    }
  }
  return out;
}

std::vector<RobotPose> observablePoses(const World& world, const planning::RobotModel& robot,
                                       const ObservableConfig& config) {
  config.validate();
  const ReachablePoses reachable(world, robot, config.grid);
  return observablePoses(reachable, config);
}

ObservableMask observableFromPoses(const World& world, const planning::RobotModel& robot,
                                   const SensorConfig& sensor, const std::vector<RobotPose>& poses,
                                   unsigned num_threads) {
  robot.validate();
  sensor.validate();
  if (num_threads > 256) {
    throw InvalidArgument("observableFromPoses: num_threads is implausibly large (> 256)");
  }
  std::vector<Pose> optical;
  optical.reserve(poses.size());
  for (const RobotPose& p : poses) optical.push_back(opticalPoseOf(robot, p).T_W_C());
  return maskFromOpticalPoses(world, sensor, optical, num_threads, nullptr);
}

ObservableMask computeObservable(const World& world, const planning::RobotModel& robot,
                                 const SensorConfig& sensor, const ObservableConfig& config,
                                 ObservableStats* stats) {
  robot.validate();
  sensor.validate();
  config.validate();
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  PoseGridConfig grid = config.grid;
  if (grid.num_threads == 0) grid.num_threads = config.num_threads;
  const ReachablePoses reachable(world, robot, grid);
  const std::vector<RobotPose> poses = observablePoses(reachable, config);
  const auto t1 = Clock::now();
  std::vector<Pose> optical;
  optical.reserve(poses.size());
  for (const RobotPose& p : poses) optical.push_back(opticalPoseOf(robot, p).T_W_C());
  uint64_t rays = 0;
  ObservableMask mask = maskFromOpticalPoses(world, sensor, optical, config.num_threads, &rays);
  mask.cache_key = observableCacheKey(world, robot, sensor, config);
  const auto t2 = Clock::now();
  if (stats) {
    stats->lattice_poses =
        config.reachable_only ? reachable.poses().size() : reachable.validPoses().size();
    stats->grid_poses = poses.size();
    stats->rays = rays;
    stats->seconds_poses = std::chrono::duration<double>(t1 - t0).count();
    stats->seconds_rays = std::chrono::duration<double>(t2 - t1).count();
    stats->from_cache = false;
  }
  return mask;
}

uint64_t observableCacheKey(const World& world, const planning::RobotModel& robot,
                            const SensorConfig& sensor, const ObservableConfig& config) {
  Hasher h;
  h.add(kMaskVersion);
  h.add(world.contentHash());
  h.add(static_cast<int>(robot.kind));
  const planning::RobotBody& b = robot.body;
  h.add(static_cast<int>(b.shape));
  for (double v :
       {b.length_m, b.width_m, b.radius_m, b.height_m, b.clearance_m, b.margin_m,
        robot.mount.R_t_S.x(), robot.mount.R_t_S.y(), robot.mount.R_t_S.z(), robot.mount.pitch_rad,
        robot.mount.yaw_offset_rad, robot.min_altitude_m, robot.max_altitude_m}) {
    h.add(v);
  }
  h.add(sensor.width_px);
  h.add(sensor.height_px);
  for (double v : {sensor.horizontal_fov_deg, sensor.vertical_fov_deg, sensor.min_range_m,
                   sensor.max_range_m}) {
    h.add(v);
  }
  h.add(static_cast<uint8_t>(sensor.no_return_as_far_point));
  for (double v : {config.grid.spacing_m, config.grid.ground_base_z_m, config.grid.altitude_step_m,
                   config.grid_spacing_m}) {
    h.add(v);
  }
  h.add(config.yaw_count);
  h.add(static_cast<uint8_t>(config.reachable_only));
  return h.h;
}

std::string observableCacheFile(uint64_t cache_key) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "observable_%016llx.bin",
                static_cast<unsigned long long>(cache_key));
  return buf;
}

void saveObservable(const ObservableMask& mask, const std::string& path) {
  if (mask.occupied.size() != mask.cells.size()) {
    throw InvalidArgument(path + ": saveObservable: occupied flags and cells differ in count");
  }
  // Fields little-endian whatever the host (a cache directory may move between machines).
  std::string out(kMagic, sizeof kMagic);
  internal::appendLe(&out, kMaskVersion);
  internal::appendLe(&out, mask.cache_key);
  internal::appendLe(&out, mask.resolution_m);
  internal::appendLe(&out, static_cast<uint64_t>(mask.num_poses));
  internal::appendLe(&out, static_cast<uint64_t>(mask.cells.size()));
  uint64_t prev = 0;
  for (uint64_t c : mask.cells) {
    putVarint(&out, c - prev);  // sorted: deltas are small
    prev = c;
  }
  std::string bits((mask.cells.size() + 7) / 8, '\0');
  for (size_t i = 0; i < mask.occupied.size(); ++i)
    if (mask.occupied[i]) bits[i / 8] = static_cast<char>(bits[i / 8] | (1 << (i % 8)));
  out += bits;
  internal::appendLe(&out, checksum(out));
  writeFileAtomically(path, [&](std::ostream& os) {
    os.write(out.data(), static_cast<std::streamsize>(out.size()));
  });
}

ObservableMask loadObservable(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the observable mask");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(path + ": read error");
  Reader r(path, data);
  r.need(sizeof kMagic, "the magic");
  if (std::memcmp(data.data(), kMagic, sizeof kMagic) != 0) {
    r.fail("not a csqmi observable mask (bad magic)");
  }
  if (data.size() < sizeof kMagic + 8) r.fail("the file is truncated");
  const uint64_t stored_sum = internal::loadLe<uint64_t>(data.data() + data.size() - 8);
  if (checksum(data.substr(0, data.size() - 8)) != stored_sum) {
    throw ParseError(path, 0, "checksum mismatch (corrupt or truncated mask)");
  }
  r.skip(sizeof kMagic, "the magic");
  const uint32_t version = r.get<uint32_t>("the version");
  if (version != kMaskVersion) {
    r.fail("mask format version " + std::to_string(version) + ", this build reads " +
           std::to_string(kMaskVersion));
  }
  ObservableMask m;
  m.cache_key = r.get<uint64_t>("the cache key");
  m.resolution_m = r.get<double>("the resolution");
  if (!(std::isfinite(m.resolution_m) && m.resolution_m > 0.0)) r.fail("bad resolution");
  m.num_poses = static_cast<size_t>(r.get<uint64_t>("the pose count"));
  const uint64_t count = r.get<uint64_t>("the cell count");
  // At least one byte per cell follows: bound the count by the file size before allocating.
  if (count > r.remaining())
    r.fail("the cell count " + std::to_string(count) + " exceeds the file");
  m.cells.reserve(static_cast<size_t>(count));
  uint64_t prev = 0;
  for (uint64_t i = 0; i < count; ++i) {
    const uint64_t d = r.varint("the cell keys");
    if (i > 0 && d == 0) r.fail("cell keys are not strictly increasing");
    prev += d;
    m.cells.push_back(prev);
  }
  const size_t nbits = static_cast<size_t>((count + 7) / 8);
  r.need(nbits + 8, "the occupancy bits");
  const size_t at = r.pos();
  m.occupied.resize(static_cast<size_t>(count));
  for (size_t i = 0; i < m.occupied.size(); ++i) {
    m.occupied[i] = (static_cast<uint8_t>(data[at + i / 8]) >> (i % 8)) & 1;
  }
  if (r.remaining() != nbits + 8) {
    throw ParseError(path, 0,
                     "byte offset " + std::to_string(at + nbits) +
                         ": unexpected bytes after the occupancy bits");
  }
  return m;
}

ObservableMask loadOrComputeObservable(const World& world, const planning::RobotModel& robot,
                                       const SensorConfig& sensor, const ObservableConfig& config,
                                       const std::string& cache_dir, ObservableStats* stats) {
  const uint64_t key = observableCacheKey(world, robot, sensor, config);
  const std::string path = (std::filesystem::path(cache_dir) / observableCacheFile(key)).string();
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    try {
      ObservableMask m = loadObservable(path);
      if (m.cache_key == key && m.resolution_m == world.resolution()) {
        if (stats) {
          *stats = ObservableStats{};
          stats->grid_poses = m.num_poses;
          stats->from_cache = true;
        }
        return m;
      }
    } catch (const Error&) {
      // A corrupt cache file is recomputed and replaced below.
    }
  }
  ObservableMask m = computeObservable(world, robot, sensor, config, stats);
  std::filesystem::create_directories(cache_dir, ec);
  if (ec) throw IoError(cache_dir + ": cannot create the cache directory: " + ec.message());
  saveObservable(m, path);
  return m;
}

void writeObservablePcd(const ObservableMask& mask, const std::string& path) {
  std::vector<Eigen::Vector3f> centres;
  std::vector<float> occ;
  centres.reserve(mask.cells.size());
  occ.reserve(mask.cells.size());
  for (size_t i = 0; i < mask.cells.size(); ++i) {
    centres.push_back(
        mapping::keyToCenter(mapping::unpackKey(mask.cells[i]), mask.resolution_m).cast<float>());
    occ.push_back(i < mask.occupied.size() && mask.occupied[i] ? 1.0f : 0.0f);
  }
  io::writePcd(path, centres, occ, "occupied");
}

}  // namespace csqmi::sim
