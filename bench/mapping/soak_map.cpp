/// @file soak_map: maps a long synthetic PCD sequence through the same pipeline as `csqmi map`
/// (io::openSequence, io::FramePrefetcher, mapping::ScanIntegrator) and records, every K frames,
/// the process's resident memory next to the map's own size. The reliability issue's soak: peak
/// RSS must be bounded by the map plus a constant number of frames, i.e. RSS - map bytes must not
/// grow with the frame count. Never part of ctest (minutes of work); run by scripts/soak_map.sh.
///
///   soak_map OUT_DIR [--frames N] [--distinct D] [--stride S] [--resolution M] [--discretize]
///                    [--every K] [--step M] [--threads T]
///
/// Defaults: 10,000 frames cycling over 50 distinct scans of the synthetic room
/// (tests/support/synthetic_room.hpp) at 640x480 subsampled by stride 2 (320x240, full field of
/// view), 0.1 m, default mode, a sample every 100 frames. Frame i's pose (TUM trajectory) follows
/// a lawnmower path (0.05 m per frame along 50 m rows 4 m apart), so the map keeps growing: a
/// leak would show as RSS growing faster than the map. Writes OUT_DIR/scans/*.pcd,
/// OUT_DIR/inputs.txt (one PCD path per frame), OUT_DIR/trajectory.txt (TUM) and
/// OUT_DIR/soak_map.csv (frame, wall_s, map_bytes, rss_bytes, peak_rss_bytes).
#include <sys/stat.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ostream>
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "csqmi/core/atomic_file.hpp"
#include "csqmi/core/error.hpp"
#include "csqmi/core/progress.hpp"
#include "csqmi/io/pcd.hpp"
#include "csqmi/io/sequence.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/scan_integrator.hpp"
#include "synthetic_room.hpp"

using namespace csqmi;

namespace {

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "soak_map: %s\nusage: soak_map OUT_DIR [--frames N] [--distinct D] [--stride S] "
               "[--resolution M] [--discretize] [--every K] [--step M] [--threads T]\n",
               why);
  std::exit(2);
}

/// Sensor (optical frame) to world pose of frame i on the lawnmower path.
Pose lawnmowerPose(long i, double step_m) {
  constexpr double kRowLength = 50.0, kRowSpacing = 4.0, kPi = 3.14159265358979323846;
  const double s = static_cast<double>(i) * step_m;
  const long row = static_cast<long>(std::floor(s / kRowLength));
  const double along = s - static_cast<double>(row) * kRowLength;
  const bool forward = row % 2 == 0;
  // A slow yaw wiggle so consecutive frames do not see exactly the same cells.
  const double yaw = (forward ? 0.0 : kPi) + 0.3 * std::sin(0.05 * static_cast<double>(i));
  Eigen::Matrix3d R_B_O;  // optical (z forward, x right, y down) to body (x forward, z up)
  R_B_O << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Pose T;
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix() * R_B_O;
  T.translation() = Eigen::Vector3d(forward ? along : kRowLength - along,
                                    static_cast<double>(row) * kRowSpacing, 0.2);
  return T;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') usage("OUT_DIR comes first");
  const std::string dir = argv[1];
  long frames = 10000, distinct = 50, stride = 2, every = 100, threads = 0;
  double resolution = 0.1, step = 0.05;
  bool discretize = false;
  for (int i = 2; i < argc; ++i) {
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) usage("a flag lacks its value");
      return argv[++i];
    };
    if (!std::strcmp(argv[i], "--frames")) {
      frames = std::atol(next());
    } else if (!std::strcmp(argv[i], "--distinct")) {
      distinct = std::atol(next());
    } else if (!std::strcmp(argv[i], "--stride")) {
      stride = std::atol(next());
    } else if (!std::strcmp(argv[i], "--resolution")) {
      resolution = std::atof(next());
    } else if (!std::strcmp(argv[i], "--discretize")) {
      discretize = true;
    } else if (!std::strcmp(argv[i], "--every")) {
      every = std::atol(next());
    } else if (!std::strcmp(argv[i], "--step")) {
      step = std::atof(next());
    } else if (!std::strcmp(argv[i], "--threads")) {
      threads = std::atol(next());
    } else {
      usage("unknown flag");
    }
  }
  if (frames < 1 || frames > 10000000) usage("--frames must lie in 1..10^7");
  if (distinct < 1 || distinct > 1000) usage("--distinct must lie in 1..1000");
  if (stride < 1 || stride > 16) usage("--stride must lie in 1..16");
  if (every < 1) usage("--every must be >= 1");
  if (!(resolution > 0.0) || !(step >= 0.0)) usage("--resolution > 0 and --step >= 0 needed");
  if (threads < 0) usage("--threads must be >= 0");

  try {
    const std::string scans_dir = dir + "/scans";
    mkdir(dir.c_str(), 0755);
    mkdir(scans_dir.c_str(), 0755);
    // The distinct scans: 640x480 rays subsampled by `stride` (the whole field of view).
    std::vector<std::string> scan_paths;
    for (long k = 0; k < distinct; ++k) {
      const test::SyntheticScan full = test::syntheticRoomScan(static_cast<int>(k));
      std::vector<Eigen::Vector3f> pts;
      for (long v = 0; v < 480; v += stride)
        for (long u = 0; u < 640; u += stride) pts.push_back(full.S_points[v * 640 + u]);
      char name[64];
      std::snprintf(name, sizeof name, "/scan_%03ld.pcd", k);
      scan_paths.push_back(scans_dir + name);
      io::writePcd(scan_paths.back(), pts);
    }
    std::string inputs, trajectory = "# stamp tx ty tz qx qy qz qw (soak_map lawnmower path)\n";
    std::vector<std::string> frame_paths;
    frame_paths.reserve(static_cast<size_t>(frames));
    for (long i = 0; i < frames; ++i) {
      frame_paths.push_back(scan_paths[static_cast<size_t>(i % distinct)]);
      inputs += frame_paths.back() + "\n";
      const Pose T = lawnmowerPose(i, step);
      const Eigen::Quaterniond q(T.rotation());
      char line[256];
      std::snprintf(line, sizeof line, "%ld %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", i,
                    T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(),
                    q.z(), q.w());
      trajectory += line;
    }
    writeFileAtomically(dir + "/inputs.txt", [&](std::ostream& o) { o << inputs; });
    writeFileAtomically(dir + "/trajectory.txt", [&](std::ostream& o) { o << trajectory; });

    const auto source = io::openSequence(frame_paths, dir + "/trajectory.txt");
    mapping::MapConfig map_cfg;
    map_cfg.resolution_m = resolution;
    mapping::OccupancyMap map(map_cfg);
    mapping::IntegratorConfig int_cfg;
    int_cfg.discretize = discretize;
    int_cfg.num_threads = static_cast<unsigned>(threads);
    mapping::ScanIntegrator integrator(map, int_cfg);

    std::printf("soak_map: %ld frames (%ld distinct %ldx%ld scans), %.3g m, %s mode\n", frames,
                distinct, 640 / stride, 480 / stride, resolution,
                discretize ? "discretize" : "default");
    std::printf("%8s %9s %12s %12s %12s %14s\n", "frame", "wall_s", "map_MiB", "rss_MiB",
                "peak_MiB", "rss-map_MiB");
    std::string csv = "frame,wall_s,map_bytes,rss_bytes,peak_rss_bytes\n";
    const auto t0 = bench::Clock::now();
    Progress progress("soak", static_cast<size_t>(frames));
    io::FramePrefetcher prefetch(*source, 1);
    double min_overhead = 1e300, max_overhead = -1e300, first_overhead = 0.0, last_overhead = 0.0;
    long samples = 0;
    while (const io::Frame* f = prefetch.next()) {
      (void)integrator.integrate(f->S_points, f->T_W_S);
      const long done = static_cast<long>(prefetch.consumed());
      progress.update(static_cast<size_t>(done));
      if (done % every != 0 && done != frames) continue;
      const size_t map_bytes = map.memoryBytes(), rss = bench::residentBytes();
      const size_t peak = bench::peakResidentBytes();
      const double overhead =
          (static_cast<double>(rss) - static_cast<double>(map_bytes)) / 1048576.0;
      if (samples++ == 0) first_overhead = overhead;
      last_overhead = overhead;
      min_overhead = std::min(min_overhead, overhead);
      max_overhead = std::max(max_overhead, overhead);
      char line[160];
      std::snprintf(line, sizeof line, "%ld,%.3f,%zu,%zu,%zu\n", done, bench::secondsSince(t0),
                    map_bytes, rss, peak);
      csv += line;
      if (done % (every * 10) == 0 || done == frames) {
        progress.finish();
        std::printf("%8ld %9.1f %12.2f %12.2f %12.2f %14.2f\n", done, bench::secondsSince(t0),
                    map_bytes / 1048576.0, rss / 1048576.0, peak / 1048576.0, overhead);
        std::fflush(stdout);
      }
    }
    progress.finish();
    writeFileAtomically(dir + "/soak_map.csv", [&](std::ostream& o) { o << csv; });
    std::printf(
        "soak_map: RSS - map bytes over %ld samples: first %.2f MiB, last %.2f, min %.2f, max "
        "%.2f MiB (last - first %+.2f MiB); final map %.2f MiB, peak RSS %.2f MiB; %.1f s\n",
        samples, first_overhead, last_overhead, min_overhead, max_overhead,
        last_overhead - first_overhead, map.memoryBytes() / 1048576.0,
        bench::peakResidentBytes() / 1048576.0, bench::secondsSince(t0));
  } catch (const Error& e) {
    std::fprintf(stderr, "soak_map: %s\n", e.what());
    return 1;
  }
  return 0;
}
