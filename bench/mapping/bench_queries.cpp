// Random point queries on a 1 M-cell OccupancyMap: the checked probability() (float logistic)
// against findLogOdds() (the bare lookup) in the same process, plus the double logistic it
// replaced, the accessor and state(). Medians over repetitions; never part of ctest.
//   cmake --build build --target bench_queries && build/bench/mapping/bench_queries [--reps N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "bench_stats.hpp"
#include "csqmi/mapping/occupancy.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/scan_integrator.hpp"
#include "synthetic_room.hpp"

using csqmi::mapping::CellState;
using csqmi::mapping::IntegratorConfig;
using csqmi::mapping::MapConfig;
using csqmi::mapping::OccupancyMap;
using csqmi::mapping::ScanIntegrator;
using csqmi::mapping::VoxelKey;

namespace {
using csqmi::bench::median;

volatile double g_sink = 0.0;
bool g_cpu_time = false;  // --cpu-time: the thread's CPU time (other processes' load excluded)

double nowNs() {
  if (g_cpu_time) {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e9 * static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec);
  }
  return std::chrono::duration<double, std::nano>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

template <class F>
double nsPerQuery(size_t n, F&& f) {
  const double t0 = nowNs();
  f();
  return (nowNs() - t0) / static_cast<double>(n);
}

struct Scene {
  const char* name;
  OccupancyMap map;
  std::vector<VoxelKey> keys;  // the random queries
};

// 1 M known cells with log-odds uniform in the clamping range: a dense 100^3 cube (2 000 blocks,
// 4 MiB of cells) or scattered at 1/8 density over a 200 x 200 x 200 box (15 625 blocks, 32 MiB:
// most queries miss the caches). Queries: uniform over the known cells (`known`) or over the
// box (`box`: mostly unknown cells for the scattered map).
Scene makeScene(const char* name, bool scattered, bool known_queries, size_t num_queries) {
  Scene s{name, OccupancyMap(), {}};
  std::mt19937_64 rng(20150526);
  const float lo = s.map.logOddsParams().min, hi = s.map.logOddsParams().max;
  std::uniform_real_distribution<float> value(lo, hi);
  std::vector<VoxelKey> known;
  const int32_t edge = scattered ? 200 : 100;
  std::uniform_int_distribution<int32_t> coord(-edge / 2, edge / 2 - 1);
  if (scattered) {
    while (s.map.numKnown() < 1000000) {
      const VoxelKey k(coord(rng), coord(rng), coord(rng));
      if (s.map.isKnown(k)) continue;
      s.map.setLogOdds(k, value(rng));
      known.push_back(k);
    }
  } else {
    for (int32_t z = -50; z < 50; ++z)
      for (int32_t y = -50; y < 50; ++y)
        for (int32_t x = -50; x < 50; ++x) {
          s.map.setLogOdds(VoxelKey(x, y, z), value(rng));
          known.push_back(VoxelKey(x, y, z));
        }
  }
  s.keys.resize(num_queries);
  std::uniform_int_distribution<size_t> pick(0, known.size() - 1);
  for (VoxelKey& k : s.keys)
    k = known_queries ? known[pick(rng)] : VoxelKey(coord(rng), coord(rng), coord(rng));
  return s;
}

// The map of the measurement (bench_mapping's query map): the 20 scans of the synthetic
// room at 0.03 m, discretized, 4.5 m range, about 1 M known cells; queries uniform over the known
// cells or over their bounding box (57% known).
Scene makeRoomScene(const char* name, bool known_queries, size_t num_queries) {
  MapConfig mc;
  mc.resolution_m = 0.03;
  Scene s{name, OccupancyMap(mc), {}};
  IntegratorConfig ic;
  ic.max_range_m = 4.5;  // as bench_mapping's scan sets
  ic.discretize = true;
  ScanIntegrator integrator(s.map, ic);
  for (const auto& scan : csqmi::test::syntheticRoomSequence(20)) {
    integrator.integrate(scan.S_points, scan.T_W_S);
  }
  std::vector<VoxelKey> known;
  s.map.forEachKnown([&](const VoxelKey& k, float) { known.push_back(k); });
  VoxelKey lo, hi;
  if (!s.map.knownBounds(&lo, &hi)) std::abort();
  std::mt19937_64 rng(20150526);
  std::uniform_int_distribution<size_t> pick(0, known.size() - 1);
  std::uniform_int_distribution<int32_t> ux(lo.x, hi.x), uy(lo.y, hi.y), uz(lo.z, hi.z);
  s.keys.resize(num_queries);
  for (VoxelKey& k : s.keys)
    k = known_queries ? known[pick(rng)] : VoxelKey(ux(rng), uy(rng), uz(rng));
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 9;
  size_t num_queries = 2000000;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--reps") == 0 && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--cpu-time") == 0) {
      g_cpu_time = true;
    } else if (std::strcmp(argv[i], "--queries") == 0 && i + 1 < argc) {
      num_queries = static_cast<size_t>(std::max(1000, std::atoi(argv[++i])));
    } else {
      std::fprintf(stderr, "usage: %s [--reps N] [--queries N] [--cpu-time]\n", argv[0]);
      return 2;
    }
  }
  std::printf(
      "random queries on ~1 M-cell maps, %zu queries, median of %d repetitions (ns/query, %s)\n",
      num_queries, reps, g_cpu_time ? "thread CPU time" : "wall time");
  std::printf("%-22s %10s %12s %14s %12s %10s %12s\n", "scene", "findLogOdds", "probability",
              "find+double", "accessor.p", "state", "prob/find");
  bool ok = true;
  // kind 0: the synthetic room (the map, the target applies); 1: a dense cube; 2: cells
  // scattered over a box 8x their number (the blocks far exceed the caches: memory-bound).
  for (const auto& [name, kind, known_q] :
       {std::tuple{"room 0.03 m, known", 0, true}, std::tuple{"room 0.03 m, bbox", 0, false},
        std::tuple{"cube, known cells", 1, true}, std::tuple{"scattered, known", 2, true},
        std::tuple{"scattered, box", 2, false}}) {
    const Scene s = kind == 0 ? makeRoomScene(name, known_q, num_queries)
                              : makeScene(name, kind == 2, known_q, num_queries);
    const OccupancyMap& map = s.map;
    const std::vector<VoxelKey>& keys = s.keys;
    std::vector<double> t_find, t_prob, t_double, t_acc, t_state;
    for (int r = 0; r < reps; ++r) {
      t_find.push_back(nsPerQuery(keys.size(), [&] {
        double sum = 0.0;
        for (const VoxelKey& k : keys) {
          const float* v = map.findLogOdds(k);
          sum += v ? *v : 0.0f;
        }
        g_sink = g_sink + sum;
      }));
      t_prob.push_back(nsPerQuery(keys.size(), [&] {
        double sum = 0.0;
        for (const VoxelKey& k : keys) sum += map.probability(k);
        g_sink = g_sink + sum;
      }));
      // What probability() did before: the lookup and the double logistic (an exp call).
      t_double.push_back(nsPerQuery(keys.size(), [&] {
        double sum = 0.0;
        for (const VoxelKey& k : keys) {
          const float* v = map.findLogOdds(k);
          sum += v ? csqmi::mapping::probabilityFromLogOdds(*v) : 0.5;
        }
        g_sink = g_sink + sum;
      }));
      t_acc.push_back(nsPerQuery(keys.size(), [&] {
        OccupancyMap::ConstAccessor acc(map);
        double sum = 0.0;
        for (const VoxelKey& k : keys) sum += acc.probability(k);
        g_sink = g_sink + sum;
      }));
      t_state.push_back(nsPerQuery(keys.size(), [&] {
        size_t occupied = 0;
        for (const VoxelKey& k : keys) occupied += map.state(k) == CellState::kOccupied;
        g_sink = g_sink + static_cast<double>(occupied);
      }));
    }
    const double f = median(t_find), p = median(t_prob);
    std::printf("%-22s %10.1f %12.1f %14.1f %12.1f %10.1f %11.2fx\n", name, f, p, median(t_double),
                median(t_acc), median(t_state), p / f);
    if (kind == 0) ok &= p <= 25.0;
    std::fflush(stdout);
  }
  std::printf("target (room map): probability() <= 25 ns per random query: %s\n",
              ok ? "met" : "NOT met");
  return 0;
}
