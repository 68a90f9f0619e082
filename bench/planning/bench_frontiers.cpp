/// @file bench_frontiers: the incremental FrontierTracker::update() after each 640 x 480 scan
/// against a full rebuild (a fresh tracker's sweep + clustering from scratch) on the same map, in
/// the same process. Target (issue 6, item 12): a frontier update after a 640 x 480 scan
/// <= 1 ms median at 0.1 m.
///
///   bench_frontiers [--scans N] [--no-discretize] [--radius M] [--cpu-time] [--csv FILE]
///
/// Scenes (0.1 m voxels, 4.5 m max range, pinhole fx = fy = 525, cx = 319.5, cy = 239.5):
///  - room: tests/support/synthetic_room.hpp, the mapping benchmark's 20 scans (the sensor moves
///    2 cm and yaws 0.5 deg per scan, so after the first scan few cells change);
///  - office: a 16 x 10 x 2.6 m office (corridor, eight rooms with doors, desks, pillars) driven
///    along the corridor (and back, beyond 59 scans), 0.25 m and a sweeping yaw per scan: every
///    scan reveals new space, as when exploring.
/// Per scan: the scan is integrated (not timed here), then the tracker's update() is timed
/// (frontier set and cluster maintenance reported separately), then a fresh tracker's rebuild()
/// on the same map. The first scan of a scene (the tracker's own first update is a rebuild) is
/// reported separately and left out of the medians.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/scan_integrator.hpp"
#include "csqmi/planning/frontiers.hpp"
#include "synthetic_room.hpp"

namespace {
using csqmi::bench::maxOf;
using csqmi::bench::median;

using csqmi::Pose;
using csqmi::mapping::IntegratorConfig;
using csqmi::mapping::MapConfig;
using csqmi::mapping::OccupancyMap;
using csqmi::mapping::ScanIntegrator;
using csqmi::planning::FrontierConfig;
using csqmi::planning::FrontierTracker;
using csqmi::planning::FrontierUpdate;
using csqmi::test::SyntheticScan;

/// Wall time (steady_clock) by default; with --cpu-time the calling thread's CPU time, which
/// leaves out time spent waiting for a core on a loaded machine. (FrontierUpdate's own
/// frontier_ms / cluster_ms split is always wall time.)
struct Clock {
  using time_point = int64_t;  // nanoseconds
  static inline bool cpu_time = false;
  static time_point now() {
    if (cpu_time) {
      timespec ts;
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      return int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
    }
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
};
double msSince(Clock::time_point t0) { return static_cast<double>(Clock::now() - t0) * 1e-6; }

// ---- the synthetic office ----
struct Office {
  Eigen::AlignedBox3d shell;                // rays hit it from inside
  std::vector<Eigen::AlignedBox3d> solids;  // rays hit them from outside
};

Office makeOffice() {
  // Bounds off the 0.1 m grid (as in the room scene) so walls do not sit on cell borders.
  Office o;
  const double x0 = -0.53, x1 = 15.47, y0 = -4.97, y1 = 5.03, z0 = -0.51, z1 = 2.09;
  o.shell = Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1));
  auto box = [&](double ax, double ay, double az, double bx, double by, double bz) {
    o.solids.emplace_back(Eigen::Vector3d(ax, ay, az), Eigen::Vector3d(bx, by, bz));
  };
  const double door_top = z0 + 2.05;
  // Corridor walls at y = -0.83 and y = +0.77 (0.1 m thick), one 1 m door per room.
  for (double wy : {-0.83, 0.77}) {
    double x = x0;
    for (int room = 0; room < 4; ++room) {
      const double door = x0 + room * 4.0 + 1.5;
      box(x, wy, z0, door, wy + 0.1, z1);                 // wall up to the door
      box(door, wy, door_top, door + 1.0, wy + 0.1, z1);  // lintel
      x = door + 1.0;
    }
    box(x, wy, z0, x1, wy + 0.1, z1);
  }
  // Partitions between rooms.
  for (int k = 1; k < 4; ++k) {
    const double px = x0 + 4.0 * k;
    box(px, y0, z0, px + 0.1, -0.83, z1);
    box(px, 0.87, z0, px + 0.1, y1, z1);
  }
  // Desks and cabinets in each room; pillars in the corridor.
  for (int k = 0; k < 4; ++k) {
    const double rx = x0 + 4.0 * k;
    box(rx + 0.6, y0 + 0.6, z0, rx + 2.0, y0 + 1.3, z0 + 0.75);
    box(rx + 2.4, y0 + 2.0, z0, rx + 3.1, y0 + 3.2, z0 + 1.8);
    box(rx + 1.1, y1 - 1.4, z0, rx + 2.5, y1 - 0.7, z0 + 0.75);
    box(rx + 0.3, y1 - 3.3, z0, rx + 0.9, y1 - 2.7, z0 + 1.1);
    box(rx + 3.55, -0.55, z0, rx + 3.8, -0.3, z1);
  }
  return o;
}

// Slab test; returns the entry parameter of a box hit from outside, or +inf.
double enterBox(const Eigen::AlignedBox3d& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < b.min()[a] || o[a] > b.max()[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (b.min()[a] - o[a]) / d[a], tb = (b.max()[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0 > 0.0 ? t0 : std::numeric_limits<double>::infinity();
}

SyntheticScan officeScan(const Office& office, const Eigen::Vector3d& origin, double yaw) {
  constexpr double kFx = 525.0, kFy = 525.0, kCx = 319.5, kCy = 239.5;
  SyntheticScan scan;
  Eigen::Matrix3d R_B_O;  // optical (z forward, x right, y down) -> body (x forward, z up)
  R_B_O << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d R_W_S = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix() * R_B_O;
  scan.T_W_S.linear() = R_W_S;
  scan.T_W_S.translation() = origin;
  scan.S_points.reserve(640 * 480);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d d_S((u - kCx) / kFx, (v - kCy) / kFy, 1.0);
      const Eigen::Vector3d d_W = R_W_S * d_S;
      double t = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        if (d_W[a] > 0.0) t = std::min(t, (office.shell.max()[a] - origin[a]) / d_W[a]);
        if (d_W[a] < 0.0) t = std::min(t, (office.shell.min()[a] - origin[a]) / d_W[a]);
      }
      for (const auto& b : office.solids) t = std::min(t, enterBox(b, origin, d_W));
      scan.S_points.push_back((t * d_S).cast<float>());
    }
  return scan;
}

std::vector<SyntheticScan> officeSequence(int scans) {
  const Office office = makeOffice();
  std::vector<SyntheticScan> out;
  out.reserve(scans);
  for (int k = 0; k < scans; ++k) {
    // Along the corridor (y = -0.03) and back, sensor 0.5 m above the floor, yaw sweeping
    // +-70 deg.
    const int leg = 59;  // scans per pass along the corridor (0.02 .. 14.77 m)
    const int step = k % (2 * leg) < leg ? k % (2 * leg) : 2 * leg - k % (2 * leg);
    const Eigen::Vector3d origin(0.02 + 0.25 * step, -0.03, -0.01);
    const double yaw = 1.22 * std::sin(0.45 * k);
    out.push_back(officeScan(office, origin, yaw));
  }
  return out;
}

// ---- one scene ----
struct SceneResult {
  std::string name;
  int scans = 0;
  double first_update_ms = 0, first_rebuild_ms = 0;
  std::vector<double> update_ms, frontier_ms, cluster_ms, rebuild_ms, rebuild_cluster_ms;
  std::vector<double> integrate_ms, changes, examined, frontier_cells, clusters, removed, added;
};

SceneResult runScene(const std::string& name, const std::vector<SyntheticScan>& scans,
                     const IntegratorConfig& ic, const FrontierConfig& fc, std::FILE* csv) {
  SceneResult r;
  r.name = name;
  r.scans = static_cast<int>(scans.size());
  MapConfig mc;
  mc.resolution_m = 0.1;
  OccupancyMap map(mc);
  map.setChangeLogging(true);
  ScanIntegrator integ(map, ic);
  FrontierTracker tracker(fc);
  for (size_t k = 0; k < scans.size(); ++k) {
    const auto ti = Clock::now();
    integ.integrate(scans[k].S_points, scans[k].T_W_S);
    const double integrate_ms = msSince(ti);
    const uint64_t log_entries = map.changeLogEnd() - tracker.consumedCursor();

    const auto t0 = Clock::now();
    const FrontierUpdate u = tracker.update(map);
    const double update_ms = msSince(t0);
    map.trimChangeLog(tracker.consumedCursor());

    FrontierTracker fresh(fc);
    const auto t1 = Clock::now();
    const FrontierUpdate ur = fresh.rebuild(map);
    const double rebuild_ms = msSince(t1);
    if (fresh.numFrontierCells() != tracker.numFrontierCells()) {
      std::fprintf(stderr, "%s scan %zu: incremental %zu frontier cells, rebuild %zu\n",
                   name.c_str(), k, tracker.numFrontierCells(), fresh.numFrontierCells());
      std::exit(1);
    }
    if (csv) {
      std::fprintf(csv, "%s,%zu,%d,%llu,%zu,%zu,%zu,%zu,%zu,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f\n",
                   name.c_str(), k, u.rebuilt ? 1 : 0, static_cast<unsigned long long>(log_entries),
                   u.cells_examined, tracker.numFrontierCells(), tracker.clusters().size(),
                   u.clusters_removed.size(), u.clusters_added.size(), update_ms, u.frontier_ms,
                   u.cluster_ms, rebuild_ms, ur.cluster_ms, integrate_ms);
    }
    if (k == 0) {
      r.first_update_ms = update_ms;
      r.first_rebuild_ms = rebuild_ms;
      continue;
    }
    r.update_ms.push_back(update_ms);
    r.frontier_ms.push_back(u.frontier_ms);
    r.cluster_ms.push_back(u.cluster_ms);
    r.rebuild_ms.push_back(rebuild_ms);
    r.rebuild_cluster_ms.push_back(ur.cluster_ms);
    r.integrate_ms.push_back(integrate_ms);
    r.changes.push_back(static_cast<double>(log_entries));
    r.examined.push_back(static_cast<double>(u.cells_examined));
    r.frontier_cells.push_back(static_cast<double>(tracker.numFrontierCells()));
    r.clusters.push_back(static_cast<double>(tracker.clusters().size()));
    r.removed.push_back(static_cast<double>(u.clusters_removed.size()));
    r.added.push_back(static_cast<double>(u.clusters_added.size()));
  }
  return r;
}

void print(const SceneResult& r) {
  std::printf("\n== %s: %d scans of 640x480 at 0.1 m (medians over scans 1..%d) ==\n",
              r.name.c_str(), r.scans, r.scans - 1);
  std::printf("  state changes per scan (log entries)   %10.0f   (max %.0f)\n", median(r.changes),
              maxOf(r.changes));
  std::printf("  cells re-tested per update             %10.0f\n", median(r.examined));
  std::printf("  frontier cells / clusters              %10.0f / %.0f\n", median(r.frontier_cells),
              median(r.clusters));
  std::printf("  clusters removed / added per update    %10.0f / %.0f\n", median(r.removed),
              median(r.added));
  std::printf("  scan integration (context)             %10.3f ms\n", median(r.integrate_ms));
  std::printf("  update(): total                        %10.3f ms   (max %.3f)\n",
              median(r.update_ms), maxOf(r.update_ms));
  std::printf("            frontier set                 %10.3f ms\n", median(r.frontier_ms));
  std::printf("            cluster maintenance          %10.3f ms\n", median(r.cluster_ms));
  std::printf("  full rebuild (fresh tracker): total    %10.3f ms\n", median(r.rebuild_ms));
  std::printf("            clustering from scratch      %10.3f ms\n", median(r.rebuild_cluster_ms));
  if (Clock::cpu_time) {
    std::printf("  (the frontier set / cluster splits are FrontierUpdate's own wall times)\n");
  }
  std::printf("  ratio rebuild / update (median)        %10.1f x\n",
              median(r.rebuild_ms) / median(r.update_ms));
  std::printf("  first scan: update (a rebuild) %.3f ms, fresh rebuild %.3f ms\n",
              r.first_update_ms, r.first_rebuild_ms);
  const double target_ms = 1.0;
  std::printf("  target update <= %.1f ms median: %s\n", target_ms,
              median(r.update_ms) <= target_ms ? "MET" : "NOT MET");
}

}  // namespace

int main(int argc, char** argv) {
  int office_scans = 60;
  bool discretize = true;
  double radius = 0.4;
  const char* csv_path = nullptr;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scans" && i + 1 < argc) {
      office_scans = std::atoi(argv[++i]);
    } else if (a == "--no-discretize") {
      discretize = false;
    } else if (a == "--radius" && i + 1 < argc) {
      radius = std::atof(argv[++i]);
    } else if (a == "--cpu-time") {
      Clock::cpu_time = true;
    } else if (a == "--csv" && i + 1 < argc) {
      csv_path = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: bench_frontiers [--scans N] [--no-discretize] [--radius M] "
                   "[--cpu-time] [--csv FILE]\n");
      return 2;
    }
  }
  IntegratorConfig ic;
  ic.max_range_m = 4.5;
  ic.discretize = discretize;
  FrontierConfig fc;
  fc.cluster_radius_m = radius;
  std::FILE* csv = csv_path ? std::fopen(csv_path, "w") : nullptr;
  if (csv) {
    std::fprintf(csv,
                 "scene,scan,rebuilt,log_entries,cells_examined,frontier_cells,clusters,"
                 "clusters_removed,clusters_added,update_ms,frontier_ms,cluster_ms,rebuild_ms,"
                 "rebuild_cluster_ms,integrate_ms\n");
  }
  std::printf(
      "bench_frontiers: 0.1 m voxels, max range 4.5 m, discretize %s, cluster radius %.2f m, "
      "min_cluster_cells %zu, clock %s\n",
      discretize ? "on" : "off", radius, fc.min_cluster_cells,
      Clock::cpu_time ? "thread CPU time" : "wall");
  const auto room = csqmi::test::syntheticRoomSequence(20);
  print(runScene("room", room, ic, fc, csv));
  const auto office = officeSequence(office_scans);
  print(runScene("office", office, ic, fc, csv));
  if (csv) std::fclose(csv);
  return 0;
}
