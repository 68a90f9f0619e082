/// @file bench_mapping: csqmi's sparse voxel hash map against liboctomap's OcTree, in the same
/// process, on the same scans. Prints medians over repetitions and csqmi-vs-OctoMap ratios, checks
/// the project's targets, and optionally writes a CSV and an SVG bar chart.
///
///   bench_mapping [--reps N] [--slow-reps N] [--queries N] [--query-res M] [--csv FILE]
///                 [--svg FILE] [--no-real] [--cpu-time] [--quick]
///
/// Fairness notes (also in docs/mapping_results.md):
///  - csqmi gets sensor-frame points + T_W_S and does the transform, the NaN filter and the range
///    checks inside the timed call. OctoMap gets a pre-transformed, NaN-free world cloud (that work
///    is not timed), which favours OctoMap slightly.
///  - Maps are created fresh for every repetition; creation and destruction are not timed.
///  - Repetitions interleave the four methods so machine load hits all of them alike.
#include <octomap/OcTree.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/scan_integrator.hpp"
#include "synthetic_room.hpp"

#ifdef CSQMI_BENCH_HAVE_IO
#include "bench_stats.hpp"
#include "csqmi/io/pcd.hpp"
#include "csqmi/io/sequence.hpp"
#endif

namespace {
using csqmi::bench::median;
using csqmi::bench::minOf;

using csqmi::Pose;
using csqmi::mapping::IntegratorConfig;
using csqmi::mapping::MapConfig;
using csqmi::mapping::OccupancyMap;
using csqmi::mapping::ScanIntegrator;
using csqmi::mapping::VoxelKey;

/// The benchmark clock: wall time (steady_clock) by default; with --cpu-time the calling thread's
/// CPU time, which leaves out the time the thread waits for a core on a loaded machine (cache
/// and memory-bandwidth contention from other processes still count).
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

/// OctoMap's key of a csqmi key: csqmi cell i = floor(c / res) = octomap key - 32768.
constexpr int kOctoKeyOffset = 32768;

double elapsedMs(Clock::time_point a, Clock::time_point b) {
  return static_cast<double>(b - a) * 1e-6;
}

/// Defeats dead-code elimination of benchmark loops.
volatile double g_sink = 0.0;

// ---------------------------------------------------------------------------------------------
// Scans
// ---------------------------------------------------------------------------------------------

/// One scan as each library takes it.
struct Scan {
  std::vector<Eigen::Vector3f> S_points;  ///< sensor frame, NaNs kept (csqmi drops them)
  Pose T_W_S = Pose::Identity();
  octomap::Pointcloud W_cloud;  ///< world frame, finite points only (for OctoMap)
  octomap::point3d W_origin;
};

Scan makeScan(std::vector<Eigen::Vector3f> S_points, const Pose& T_W_S) {
  Scan s;
  s.S_points = std::move(S_points);
  s.T_W_S = T_W_S;
  s.W_cloud.reserve(s.S_points.size());
  for (const Eigen::Vector3f& p : s.S_points) {
    if (!p.allFinite()) continue;
    // The same double arithmetic as csqmi's integrator, rounded to OctoMap's float point3d.
    const Eigen::Vector3d w = T_W_S.linear() * p.cast<double>() + T_W_S.translation();
    s.W_cloud.push_back(static_cast<float>(w.x()), static_cast<float>(w.y()),
                        static_cast<float>(w.z()));
  }
  const Eigen::Vector3d o = T_W_S.translation();
  s.W_origin = octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                static_cast<float>(o.z()));
  return s;
}

struct ScanSet {
  std::string name;
  std::vector<Scan> scans;
  double resolution_m = 0.1;
  double max_range_m = 4.5;
  size_t points_per_scan = 0;
};

// ---------------------------------------------------------------------------------------------
// Insertion
// ---------------------------------------------------------------------------------------------

enum Method { kCsqmi = 0, kCsqmiDiscretize, kOctomap, kOctomapDiscretize, kNumMethods };
const char* const kMethodNames[kNumMethods] = {"csqmi default", "csqmi discretize",
                                               "OctoMap default", "OctoMap discretize"};

/// Memory and size of a finished map.
struct MapSize {
  size_t known_cells = 0;    ///< csqmi: numKnown; OctoMap: leafs expanded to the finest depth
  size_t octomap_leafs = 0;  ///< OctoMap: leafs as stored (pruned)
  size_t bytes = 0;          ///< csqmi memoryBytes(); OctoMap memoryUsage()
};

size_t expandedLeafCount(const octomap::OcTree& tree) {
  const unsigned max_depth = tree.getTreeDepth();
  size_t n = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    n += size_t{1} << (3 * (max_depth - it.getDepth()));
  }
  return n;
}

struct InsertResult {
  std::vector<double> scan_ms[kNumMethods];  ///< every scan of every repetition
  std::vector<double> rep_ms[kNumMethods];   ///< total of one repetition
  MapSize size[kNumMethods];
};

InsertResult benchInsertion(const ScanSet& set, int reps, int slow_reps, unsigned threads) {
  InsertResult r;
  IntegratorConfig ic;
  ic.num_threads = threads;  // csqmi's ray-casting threads (OctoMap here runs on one)
  ic.max_range_m = set.max_range_m;
  MapConfig mc;
  mc.resolution_m = set.resolution_m;
  for (int rep = 0; rep < reps; ++rep) {
    for (int m = 0; m < kNumMethods; ++m) {
      if (m == kOctomap && rep >= slow_reps) continue;
      double total = 0.0;
      if (m == kCsqmi || m == kCsqmiDiscretize) {
        IntegratorConfig c = ic;
        c.discretize = m == kCsqmiDiscretize;
        OccupancyMap map(mc);
        ScanIntegrator integrator(map, c);
        for (const Scan& s : set.scans) {
          const auto t0 = Clock::now();
          integrator.integrate(s.S_points, s.T_W_S);
          const auto t1 = Clock::now();
          r.scan_ms[m].push_back(elapsedMs(t0, t1));
          total += elapsedMs(t0, t1);
        }
        r.size[m] = {map.numKnown(), 0, map.memoryBytes()};
      } else {
        octomap::OcTree tree(set.resolution_m);
        const bool discretize = m == kOctomapDiscretize;
        for (const Scan& s : set.scans) {
          const auto t0 = Clock::now();
          tree.insertPointCloud(s.W_cloud, s.W_origin, set.max_range_m, false, discretize);
          const auto t1 = Clock::now();
          r.scan_ms[m].push_back(elapsedMs(t0, t1));
          total += elapsedMs(t0, t1);
        }
        r.size[m] = {expandedLeafCount(tree), tree.getNumLeafNodes(), tree.memoryUsage()};
      }
      r.rep_ms[m].push_back(total);
    }
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// Queries, iteration, memory on a large map
// ---------------------------------------------------------------------------------------------

struct QueryResult {
  size_t known_cells = 0, octomap_leafs = 0, octomap_expanded = 0;
  size_t csqmi_bytes = 0, octomap_bytes = 0;
  double known_fraction_bbox = 0.0;  ///< fraction of the bbox keys that are known
  // ns per query / per cell, one value per repetition
  std::vector<double> csqmi_prob_known, csqmi_find_known, octo_known;
  std::vector<double> csqmi_prob_bbox, csqmi_find_bbox, octo_bbox;
  std::vector<double> csqmi_iter, octo_iter_leaf, octo_iter_cell;
  // findLogOdds + probabilityFromLogOddsF (float) vs + probabilityFromLogOdds (double), random
  // known keys; and the two functions alone over the same log-odds values (no map lookup).
  std::vector<double> lookup_prob_f_known, lookup_prob_d_known, prob_f_only, prob_d_only;
};

template <class F>
double timeNsPer(size_t n, F&& f) {
  const auto t0 = Clock::now();
  f();
  const auto t1 = Clock::now();
  return static_cast<double>(t1 - t0) / static_cast<double>(n);
}

QueryResult benchQueries(const ScanSet& set, size_t num_queries, int reps) {
  QueryResult q;
  MapConfig mc;
  mc.resolution_m = set.resolution_m;
  OccupancyMap map(mc);
  IntegratorConfig ic;
  ic.max_range_m = set.max_range_m;
  ic.discretize = true;  // the same map as OctoMap's discretize = true, built fast
  ScanIntegrator integrator(map, ic);
  octomap::OcTree tree(set.resolution_m);
  for (const Scan& s : set.scans) {
    integrator.integrate(s.S_points, s.T_W_S);
    tree.insertPointCloud(s.W_cloud, s.W_origin, set.max_range_m, false, true);
  }
  q.known_cells = map.numKnown();
  q.csqmi_bytes = map.memoryBytes();
  q.octomap_leafs = tree.getNumLeafNodes();
  q.octomap_expanded = expandedLeafCount(tree);
  q.octomap_bytes = tree.memoryUsage();

  std::vector<VoxelKey> known;
  known.reserve(map.numKnown());
  map.forEachKnown([&](const VoxelKey& k, float) { known.push_back(k); });
  VoxelKey lo, hi;
  if (!map.knownBounds(&lo, &hi)) return q;

  std::mt19937_64 rng(20150526);
  std::vector<VoxelKey> keys_known(num_queries), keys_bbox(num_queries);
  std::uniform_int_distribution<size_t> pick(0, known.size() - 1);
  for (auto& k : keys_known) k = known[pick(rng)];
  std::uniform_int_distribution<int32_t> ux(lo.x, hi.x), uy(lo.y, hi.y), uz(lo.z, hi.z);
  size_t bbox_known = 0;
  for (auto& k : keys_bbox) {
    k = VoxelKey(ux(rng), uy(rng), uz(rng));
    bbox_known += map.isKnown(k);
  }
  q.known_fraction_bbox = static_cast<double>(bbox_known) / static_cast<double>(num_queries);
  auto toOcto = [](const std::vector<VoxelKey>& v) {
    std::vector<octomap::OcTreeKey> o(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
      o[i] = octomap::OcTreeKey(static_cast<octomap::key_type>(v[i].x + kOctoKeyOffset),
                                static_cast<octomap::key_type>(v[i].y + kOctoKeyOffset),
                                static_cast<octomap::key_type>(v[i].z + kOctoKeyOffset));
    }
    return o;
  };
  const std::vector<octomap::OcTreeKey> okeys_known = toOcto(keys_known);
  const std::vector<octomap::OcTreeKey> okeys_bbox = toOcto(keys_bbox);

  auto csqmiProb = [&](const std::vector<VoxelKey>& keys) {
    return timeNsPer(keys.size(), [&] {
      double sum = 0.0;
      for (const VoxelKey& k : keys) sum += map.probability(k);
      g_sink = g_sink + sum;
    });
  };
  auto csqmiFind = [&](const std::vector<VoxelKey>& keys) {
    return timeNsPer(keys.size(), [&] {
      double sum = 0.0;
      for (const VoxelKey& k : keys) {
        const float* v = map.findLogOdds(k);
        if (v) sum += *v;
      }
      g_sink = g_sink + sum;
    });
  };
  // OctoMap's equivalent of probability(): search() plus the node's probability, 0.5 if absent.
  auto octoSearch = [&](const std::vector<octomap::OcTreeKey>& keys) {
    return timeNsPer(keys.size(), [&] {
      double sum = 0.0;
      for (const octomap::OcTreeKey& k : keys) {
        const octomap::OcTreeNode* n = tree.search(k);
        sum += n ? n->getOccupancy() : 0.5;
      }
      g_sink = g_sink + sum;
    });
  };
  auto lookupProbF = [&](const std::vector<VoxelKey>& keys) {
    return timeNsPer(keys.size(), [&] {
      float sum = 0.0f;
      for (const VoxelKey& k : keys) {
        const float* v = map.findLogOdds(k);
        sum += v ? csqmi::mapping::probabilityFromLogOddsF(*v) : 0.5f;
      }
      g_sink = g_sink + sum;
    });
  };
  auto lookupProbD = [&](const std::vector<VoxelKey>& keys) {
    return timeNsPer(keys.size(), [&] {
      double sum = 0.0;
      for (const VoxelKey& k : keys) {
        const float* v = map.findLogOdds(k);
        sum += v ? csqmi::mapping::probabilityFromLogOdds(*v) : 0.5;
      }
      g_sink = g_sink + sum;
    });
  };
  std::vector<float> known_log_odds(keys_known.size());
  for (size_t i = 0; i < keys_known.size(); ++i)
    known_log_odds[i] = *map.findLogOdds(keys_known[i]);
  for (int rep = 0; rep < reps; ++rep) {
    q.lookup_prob_f_known.push_back(lookupProbF(keys_known));
    q.lookup_prob_d_known.push_back(lookupProbD(keys_known));
    q.prob_f_only.push_back(timeNsPer(known_log_odds.size(), [&] {
      float sum = 0.0f;
      for (float l : known_log_odds) sum += csqmi::mapping::probabilityFromLogOddsF(l);
      g_sink = g_sink + sum;
    }));
    q.prob_d_only.push_back(timeNsPer(known_log_odds.size(), [&] {
      double sum = 0.0;
      for (float l : known_log_odds) sum += csqmi::mapping::probabilityFromLogOdds(l);
      g_sink = g_sink + sum;
    }));
    q.csqmi_prob_known.push_back(csqmiProb(keys_known));
    q.csqmi_find_known.push_back(csqmiFind(keys_known));
    q.octo_known.push_back(octoSearch(okeys_known));
    q.csqmi_prob_bbox.push_back(csqmiProb(keys_bbox));
    q.csqmi_find_bbox.push_back(csqmiFind(keys_bbox));
    q.octo_bbox.push_back(octoSearch(okeys_bbox));

    q.csqmi_iter.push_back(timeNsPer(map.numKnown(), [&] {
      double sum = 0.0;
      map.forEachKnown([&](const VoxelKey& k, float v) { sum += v + k.x; });
      g_sink = g_sink + sum;
    }));
    double leaf_ns = timeNsPer(q.octomap_leafs, [&] {
      double sum = 0.0;
      for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
        sum += it->getLogOdds() + it.getKey()[0];
      }
      g_sink = g_sink + sum;
    });
    q.octo_iter_leaf.push_back(leaf_ns);
    q.octo_iter_cell.push_back(leaf_ns * static_cast<double>(q.octomap_leafs) /
                               static_cast<double>(q.octomap_expanded));
  }
  return q;
}

// ---------------------------------------------------------------------------------------------
// Reporting
// ---------------------------------------------------------------------------------------------

struct CsvRow {
  std::string section, scene, method, metric;
  double median, min;
  size_t samples;
};

std::string fmt(double v, int prec = 2) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", prec, v);
  return buf;
}

struct Check {
  std::string what;
  double measured, target;
  bool pass;
};

std::string loadLine() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

void writeSvg(const std::string& path, const std::vector<std::string>& scenes,
              const std::vector<std::array<double, kNumMethods>>& ms) {
  // Grouped horizontal bars of median ms per scan, log10 axis from 0.1 ms to 1000 ms.
  const int row_h = 16, group_gap = 14, left = 200, width = 560;
  const int n = static_cast<int>(scenes.size());
  const int height = 60 + n * (kNumMethods * row_h + group_gap) + 40;
  const char* colors[kNumMethods] = {"#1b9e77", "#66a61e", "#d95f02", "#e6ab02"};
  auto x = [&](double v) {
    const double lv = std::log10(std::max(v, 0.1));
    return left + (lv + 1.0) / 4.0 * width;
  };
  std::ofstream f(path);
  f << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << left + width + 120 << "\" height=\""
    << height << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  f << "<text x=\"10\" y=\"20\" font-size=\"14\">Median ms per scan (log scale), csqmi vs "
       "OctoMap</text>\n";
  for (int d = 0; d <= 4; ++d) {
    const double v = std::pow(10.0, d - 1);
    const double xx = x(v);
    f << "<line x1=\"" << xx << "\" y1=\"35\" x2=\"" << xx << "\" y2=\"" << height - 30
      << "\" stroke=\"#ccc\"/>\n<text x=\"" << xx - 10 << "\" y=\"" << height - 15 << "\">"
      << (v < 1 ? "0.1" : fmt(v, 0)) << " ms</text>\n";
  }
  int y = 45;
  for (int s = 0; s < n; ++s) {
    f << "<text x=\"10\" y=\"" << y + 2 * row_h << "\">" << scenes[s] << "</text>\n";
    for (int m = 0; m < kNumMethods; ++m) {
      const double v = ms[s][m];
      f << "<rect x=\"" << left << "\" y=\"" << y << "\" width=\"" << x(v) - left << "\" height=\""
        << row_h - 3 << "\" fill=\"" << colors[m] << "\"/>\n";
      f << "<text x=\"" << x(v) + 4 << "\" y=\"" << y + row_h - 5 << "\">" << kMethodNames[m] << " "
        << fmt(v, v < 10 ? 2 : 1) << "</text>\n";
      y += row_h;
    }
    y += group_gap;
  }
  f << "</svg>\n";
}

struct Options {
  int reps = 7;
  int slow_reps = 3;
  int query_reps = 5;
  size_t queries = 1000000;
  double query_res = 0.03;
  bool real = true;
  unsigned threads = 1;  ///< csqmi IntegratorConfig::num_threads
  bool cpu_time = false;
  std::string csv, svg;
};

void usage() {
  std::cout << "usage: bench_mapping [--reps N] [--slow-reps N] [--queries N] [--query-res M]\n"
               "                     [--csv FILE] [--svg FILE] [--no-real] [--cpu-time] [--quick]\n"
               "  --reps N       repetitions of each insertion benchmark (default 7)\n"
               "  --slow-reps N  repetitions of OctoMap default insertion (default 3)\n"
               "  --queries N    random queries per repetition (default 1000000)\n"
               "  --query-res M  resolution of the query/iteration map (default 0.03 m)\n"
               "  --no-real      synthetic scene only\n"
               "  --cpu-time     time with the thread's CPU clock instead of the wall clock\n"
               "  --threads N    csqmi ray-casting threads (default 1; OctoMap always runs on 1)\n"
               "  --quick        --reps 2 --slow-reps 1 --queries 200000\n";
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "bench_mapping: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--reps")
      opt.reps = std::stoi(next());
    else if (a == "--slow-reps")
      opt.slow_reps = std::stoi(next());
    else if (a == "--queries")
      opt.queries = std::stoul(next());
    else if (a == "--query-res")
      opt.query_res = std::stod(next());
    else if (a == "--csv")
      opt.csv = next();
    else if (a == "--svg")
      opt.svg = next();
    else if (a == "--no-real")
      opt.real = false;
    else if (a == "--cpu-time")
      opt.cpu_time = true;
    else if (a == "--threads")
      opt.threads = static_cast<unsigned>(std::stoul(next()));
    else if (a == "--quick") {
      opt.reps = 2;
      opt.slow_reps = 1;
      opt.queries = 200000;
      opt.query_reps = 3;
    } else if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else {
      std::cerr << "bench_mapping: unknown option " << a << "\n";
      usage();
      return 2;
    }
  }
  opt.slow_reps = std::min(opt.slow_reps, opt.reps);
  Clock::cpu_time = opt.cpu_time;

  std::cout << "bench_mapping: csqmi vs OctoMap "
            << "(liboctomap, same process)\n";
  std::cout << "load average at start: " << loadLine() << "\n";
  std::cout << "reps " << opt.reps << " (OctoMap default " << opt.slow_reps << "), queries "
            << opt.queries << " x " << opt.query_reps
            << ", clock: " << (opt.cpu_time ? "thread CPU time" : "wall (steady_clock)")
            << ", csqmi threads: " << opt.threads << "\n\n";

  std::vector<ScanSet> sets;
  {
    ScanSet s;
    s.name = "synthetic room 640x480 x20";
    for (auto& sc : csqmi::test::syntheticRoomSequence(20)) {
      s.scans.push_back(makeScan(std::move(sc.S_points), sc.T_W_S));
    }
    s.points_per_scan = 640 * 480;
    sets.push_back(std::move(s));
  }
#ifdef CSQMI_BENCH_HAVE_IO
  if (opt.real) {
    const std::string data = CSQMI_DATA_DIR;
    {
      csqmi::io::PcdCloud c = csqmi::io::readPcd(data + "/fixtures/pcl/office1.pcd");
      ScanSet s;
      s.name = "office1.pcd 640x480 (NaNs)";
      s.points_per_scan = c.points.size();
      s.scans.push_back(makeScan(std::move(c.points), c.T_W_S));
      sets.push_back(std::move(s));
    }
    for (const char* seq : {"slambook2_living_room", "sun3d_studyroom"}) {
      auto src = csqmi::io::openSequence({data + "/sequences/" + seq + "/pcd_stride2"});
      ScanSet s;
      s.name = std::string(seq) + " x" + std::to_string(src->size());
      size_t pts = 0;
      for (size_t i = 0; i < src->size(); ++i) {
        csqmi::io::Frame f = src->frame(i);
        pts += f.S_points.size();
        s.scans.push_back(makeScan(std::move(f.S_points), f.T_W_S));
      }
      s.points_per_scan = src->size() ? pts / src->size() : 0;
      sets.push_back(std::move(s));
    }
  }
#else
  if (opt.real) std::cout << "(built without csqmi::io: real scans skipped)\n";
#endif

  std::vector<CsvRow> csv;
  std::vector<Check> checks;
  std::vector<std::string> svg_scenes;
  std::vector<std::array<double, kNumMethods>> svg_ms;

  std::cout << "== Insertion: ms per scan (median over every scan of every repetition; min in "
               "brackets), 0.1 m, max range 4.5 m ==\n";
  std::printf("%-30s %8s | %-17s %-17s %-17s %-17s | %9s %9s\n", "scene", "pts/scan",
              kMethodNames[0], kMethodNames[1], kMethodNames[2], kMethodNames[3], "def/def",
              "disc/disc");
  for (const ScanSet& set : sets) {
    const InsertResult r = benchInsertion(set, opt.reps, opt.slow_reps, opt.threads);
    std::array<double, kNumMethods> med{};
    std::printf("%-30s %8zu |", set.name.c_str(), set.points_per_scan);
    for (int m = 0; m < kNumMethods; ++m) {
      med[m] = median(r.scan_ms[m]);
      const std::string cell = fmt(med[m], med[m] < 10 ? 2 : 1) + " [" +
                               fmt(minOf(r.scan_ms[m]), med[m] < 10 ? 2 : 1) + "]";
      std::printf(" %-17s", cell.c_str());
      csv.push_back({"insert", set.name, kMethodNames[m], "ms_per_scan", med[m],
                     minOf(r.scan_ms[m]), r.scan_ms[m].size()});
      csv.push_back({"insert", set.name, kMethodNames[m], "ms_per_sequence", median(r.rep_ms[m]),
                     minOf(r.rep_ms[m]), r.rep_ms[m].size()});
      csv.push_back({"insert", set.name, kMethodNames[m], "known_cells",
                     static_cast<double>(r.size[m].known_cells),
                     static_cast<double>(r.size[m].known_cells), 1});
      csv.push_back({"insert", set.name, kMethodNames[m], "bytes_per_known_cell",
                     static_cast<double>(r.size[m].bytes) / r.size[m].known_cells,
                     static_cast<double>(r.size[m].bytes) / r.size[m].known_cells, 1});
    }
    const double ratio_def = med[kOctomap] / med[kCsqmi];
    const double ratio_disc = med[kOctomapDiscretize] / med[kCsqmiDiscretize];
    std::printf(" | %8.1fx %8.1fx\n", ratio_def, ratio_disc);
    csv.push_back(
        {"insert", set.name, "ratio OctoMap/csqmi default", "speedup", ratio_def, ratio_def, 1});
    csv.push_back({"insert", set.name, "ratio OctoMap/csqmi discretize", "speedup", ratio_disc,
                   ratio_disc, 1});
    checks.push_back({"insertion " + set.name + ": csqmi default vs OctoMap default >= 20x",
                      ratio_def, 20.0, ratio_def >= 20.0});
    checks.push_back({"insertion " + set.name + ": csqmi discretize vs OctoMap discretize >= 5x",
                      ratio_disc, 5.0, ratio_disc >= 5.0});
    // Map sizes after the whole sequence.
    std::printf(
        "%-30s %8s   known cells: csqmi %zu / %zu, OctoMap %zu / %zu (leafs %zu / %zu); "
        "bytes/known cell: csqmi %.1f / %.1f, OctoMap %.1f / %.1f\n",
        "", "", r.size[kCsqmi].known_cells, r.size[kCsqmiDiscretize].known_cells,
        r.size[kOctomap].known_cells, r.size[kOctomapDiscretize].known_cells,
        r.size[kOctomap].octomap_leafs, r.size[kOctomapDiscretize].octomap_leafs,
        double(r.size[kCsqmi].bytes) / r.size[kCsqmi].known_cells,
        double(r.size[kCsqmiDiscretize].bytes) / r.size[kCsqmiDiscretize].known_cells,
        double(r.size[kOctomap].bytes) / r.size[kOctomap].known_cells,
        double(r.size[kOctomapDiscretize].bytes) / r.size[kOctomapDiscretize].known_cells);
    std::fflush(stdout);
    svg_scenes.push_back(set.name);
    svg_ms.push_back(med);
  }

  // Query / iteration / memory map: the synthetic room at a finer resolution (~1 M known cells).
  ScanSet qset;
  qset.name = "synthetic room @" + fmt(opt.query_res, 3) + " m";
  qset.resolution_m = opt.query_res;
  qset.scans = sets.front().scans;
  const QueryResult q = benchQueries(qset, opt.queries, opt.query_reps);
  std::cout << "\n== Queries, iteration, memory: " << qset.name << ", 20 scans, discretize ==\n";
  std::printf("known cells: csqmi %zu, OctoMap %zu expanded (%zu leafs); bbox keys known: %.1f%%\n",
              q.known_cells, q.octomap_expanded, q.octomap_leafs, 100.0 * q.known_fraction_bbox);
  std::printf("%-44s %16s %16s %9s\n", "metric (median [min] over repetitions)", "csqmi", "OctoMap",
              "OctoMap/csqmi");
  auto row = [&](const std::string& metric, const std::vector<double>& a,
                 const std::vector<double>& b) {
    const double ma = median(a), mb = median(b);
    const std::string ca = fmt(ma) + " [" + fmt(minOf(a)) + "]";
    const std::string cb = fmt(mb) + " [" + fmt(minOf(b)) + "]";
    std::printf("%-44s %16s %16s %8.2fx\n", metric.c_str(), ca.c_str(), cb.c_str(), mb / ma);
    csv.push_back({"query", qset.name, "csqmi", metric, ma, minOf(a), a.size()});
    csv.push_back({"query", qset.name, "OctoMap", metric, mb, minOf(b), b.size()});
    return ma;
  };
  const double qk =
      row("random query, known keys: probability() ns", q.csqmi_prob_known, q.octo_known);
  row("random query, known keys: findLogOdds() ns", q.csqmi_find_known, q.octo_known);
  const double qb =
      row("random query, bbox keys: probability() ns", q.csqmi_prob_bbox, q.octo_bbox);
  row("random query, bbox keys: findLogOdds() ns", q.csqmi_find_bbox, q.octo_bbox);
  // Float vs double logistic: same process, same keys, same log-odds values.
  auto floatVsDouble = [&](const std::string& metric, const std::vector<double>& f,
                           const std::vector<double>& d) {
    const double mf = median(f), md = median(d);
    const std::string cf = fmt(mf) + " [" + fmt(minOf(f)) + "]";
    const std::string cd = fmt(md) + " [" + fmt(minOf(d)) + "]";
    std::printf("%-44s %16s %16s %8.2fx\n", metric.c_str(), cf.c_str(), cd.c_str(), md / mf);
    csv.push_back({"query", qset.name, "csqmi float logistic", metric, mf, minOf(f), f.size()});
    csv.push_back({"query", qset.name, "csqmi double logistic", metric, md, minOf(d), d.size()});
  };
  std::printf("%-44s %16s %16s %9s\n", "probability: float vs double logistic", "float", "double",
              "dbl/float");
  floatVsDouble("known keys: findLogOdds + logistic ns", q.lookup_prob_f_known,
                q.lookup_prob_d_known);
  floatVsDouble("logistic alone (known cells' values) ns", q.prob_f_only, q.prob_d_only);
  row("iterate known cells: ns/cell (OctoMap/leaf)", q.csqmi_iter, q.octo_iter_leaf);
  row("iterate known cells: ns/cell (OctoMap/cell)", q.csqmi_iter, q.octo_iter_cell);
  const double bpc_csqmi = static_cast<double>(q.csqmi_bytes) / q.known_cells;
  const double bpc_octo = static_cast<double>(q.octomap_bytes) / q.octomap_expanded;
  const double bpl_octo = static_cast<double>(q.octomap_bytes) / q.octomap_leafs;
  std::printf("%-44s %16.2f %16.2f %8.2fx\n", "bytes per known cell (OctoMap: expanded)", bpc_csqmi,
              bpc_octo, bpc_octo / bpc_csqmi);
  std::printf("%-44s %16.2f %16.2f %8.2fx\n", "bytes per known cell (OctoMap: per leaf)", bpc_csqmi,
              bpl_octo, bpl_octo / bpc_csqmi);
  std::printf("%-44s %16zu %16zu\n", "bytes total (memoryBytes / memoryUsage)", q.csqmi_bytes,
              q.octomap_bytes);
  csv.push_back({"memory", qset.name, "csqmi", "bytes_per_known_cell", bpc_csqmi, bpc_csqmi, 1});
  csv.push_back(
      {"memory", qset.name, "OctoMap", "bytes_per_known_cell_expanded", bpc_octo, bpc_octo, 1});
  csv.push_back(
      {"memory", qset.name, "OctoMap", "bytes_per_leaf_unexpanded", bpl_octo, bpl_octo, 1});
  checks.push_back({"random query (known keys) <= 25 ns", qk, 25.0, qk <= 25.0});
  checks.push_back({"random query (bbox keys) <= 25 ns", qb, 25.0, qb <= 25.0});
  checks.push_back(
      {"bytes per known cell <= OctoMap's (expanded)", bpc_csqmi, bpc_octo, bpc_csqmi <= bpc_octo});

  std::cout << "\n== Checks ==\n";
  int failed = 0;
  for (const Check& c : checks) {
    std::printf("[%s] %-78s measured %.2f, target %.2f\n", c.pass ? "PASS" : "FAIL", c.what.c_str(),
                c.measured, c.target);
    failed += !c.pass;
  }
  std::cout << "load average at end: " << loadLine() << "\n";

  if (!opt.csv.empty()) {
    std::ofstream f(opt.csv);
    f << "section,scene,method,metric,median,min,samples\n";
    for (const CsvRow& r : csv) {
      f << r.section << ",\"" << r.scene << "\",\"" << r.method << "\"," << r.metric << ","
        << r.median << "," << r.min << "," << r.samples << "\n";
    }
    std::cout << "wrote " << opt.csv << "\n";
  }
  if (!opt.svg.empty()) {
    writeSvg(opt.svg, svg_scenes, svg_ms);
    std::cout << "wrote " << opt.svg << "\n";
  }
  return failed == 0 ? 0 : 1;
}
