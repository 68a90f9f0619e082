// The roadmap's time per planning step (never part of ctest): the cold step and warm steps
// (grow 300 samples + travelTimes to 80 goals) on the analytic rooms world of the roadmap's tests
// (tests/planning/analytic_worlds.hpp), with every isValid equivalent (one per isValid, one per
// 5 cm or 5 deg of motion: a checker at half-voxel steps of a 0.1 m map) busy-waiting COST_US, on
// 1 and 2 threads. The peer is the same work on one thread: the ratio is the threads' speed-up.
//
//   bench_roadmap [--cost-us US] [--steps N]     (default 4 us, the measured cost of an isValid
//                                                 on geb079, docs/planning_results.md; 7 steps)
//
// With --cost-us 0 the CPU time is the roadmap's own work plus the analytic world's (1 cm motion
// sampling).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "analytic_worlds.hpp"
#include "bench_stats.hpp"
#include "csqmi/planning/roadmap.hpp"

using namespace csqmi::test::analytic;
using csqmi::bench::Clock;
using csqmi::bench::median;
using csqmi::bench::secondsSince;
using csqmi::bench::threadCpuSeconds;
using csqmi::planning::Roadmap;

int main(int argc, char** argv) {
  double cost_us = 4.0;
  long steps = 7;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--cost-us") && i + 1 < argc) {
      cost_us = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--steps") && i + 1 < argc) {
      steps = std::atol(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_roadmap [--cost-us US] [--steps N]\n");
      return 2;
    }
  }
  if (!(cost_us >= 0.0) || cost_us > 1000.0 || steps < 1 || steps > 1000) {
    std::fprintf(stderr, "bench_roadmap: --cost-us must lie in 0..1000, --steps in 1..1000\n");
    return 2;
  }
  std::printf(
      "roadmap on the analytic rooms world (16 x 12 m), ground cylinder, %.1f us per isValid "
      "equivalent, %ld warm steps\n",
      cost_us, steps);
  std::printf("%-7s %12s %14s %14s %10s %16s %14s %10s %6s %6s\n", "threads", "cold_ms", "grow_ms",
              "grow_cpu_ms", "grow_eq", "travel_ms", "travel_cpu_ms", "travel_eq", "V", "E");
  double grow1 = 0.0, travel1 = 0.0;
  for (size_t threads : {size_t{1}, size_t{2}}) {
    AnalyticWorld w = roomsWorld(groundCylinder());
    w.cost_us = cost_us;
    RoadmapConfig cfg = configFor(w, 23);
    cfg.num_threads = threads;
    Roadmap rm(w.robot(), cfg);
    const RobotPose start(1.0, 1.0, 0.0, 0.3);
    const auto goals = sampleGoals(w, 80, 231, w.space());
    auto t0 = Clock::now();
    rm.growStep(w);
    const double cold_ms = 1e3 * secondsSince(t0);
    std::vector<double> g_ms, g_cpu, g_eq, t_ms, t_cpu, t_eq;
    for (long step = 0; step < steps; ++step) {
      w.resetCounters();
      double c0 = threadCpuSeconds();
      t0 = Clock::now();
      rm.growStep(w);
      g_ms.push_back(1e3 * secondsSince(t0));
      g_cpu.push_back(1e3 * (threadCpuSeconds() - c0));
      g_eq.push_back(w.equivalents());
      w.resetCounters();
      c0 = threadCpuSeconds();
      t0 = Clock::now();
      const auto res = rm.travelTimes(w, start, goals);
      t_ms.push_back(1e3 * secondsSince(t0));
      t_cpu.push_back(1e3 * (threadCpuSeconds() - c0));
      t_eq.push_back(w.equivalents());
      if (res.size() != goals.size()) {
        std::fprintf(stderr, "bench_roadmap: travelTimes returned %zu results for %zu goals\n",
                     res.size(), goals.size());
        return 1;
      }
    }
    std::printf("%-7zu %12.0f %14.1f %14.1f %10.0f %16.1f %14.1f %10.0f %6zu %6zu\n", threads,
                cold_ms, median(g_ms), median(g_cpu), median(g_eq), median(t_ms), median(t_cpu),
                median(t_eq), rm.numVertices(), rm.numEdges());
    if (threads == 1) {
      grow1 = median(g_ms);
      travel1 = median(t_ms);
    } else {
      std::printf("2 threads vs 1 (medians, wall): grow %.2fx, travelTimes %.2fx faster\n",
                  grow1 / median(g_ms), travel1 / median(t_ms));
    }
  }
  std::printf("(grow/travel: warm-step medians; *_cpu_ms: calling thread only)\n");
  return 0;
}
