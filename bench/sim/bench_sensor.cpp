// Simulated depth sensor and observable mask on the bundled building maps (never part of ctest).
//
//   bench_sensor [--frames N] [--mask] [--threads T] [--world PATH]...
//
// Per world: load time, grid size, the reachable lattice (ground robot) and its most open start;
// the sensor's median time per frame at 160 x 120 and 640 x 480 (rays per second) from N
// reachable poses drawn with fixed seeds, with the true-range walk alone as a same-process
// peer (capture = walk + noise + point output); with --mask, the observable mask for the ground
// and the aerial robot (poses, rays, seconds, cells) at T threads and at 1 thread (same mask?).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "csqmi/planning/robot.hpp"
#include "csqmi/sim/observable.hpp"
#include "csqmi/sim/sensor.hpp"
#include "csqmi/sim/world.hpp"

using namespace csqmi;
using Clock = std::chrono::steady_clock;

namespace {
using csqmi::bench::median;
using csqmi::bench::processCpuSeconds;
using csqmi::bench::secondsSince;
using csqmi::bench::threadCpuSeconds;

void benchSensor(const sim::World& world, const sim::ReachablePoses& reach,
                 const planning::RobotModel& robot, int width, int height, int frames) {
  sim::SensorConfig sc;
  sc.width_px = width;
  sc.height_px = height;
  const sim::SimulatedDepthSensor sensor(sc);
  std::mt19937_64 noise(7);
  std::vector<double> t_capture, t_walk;  // thread CPU seconds: robust to a loaded machine
  size_t hits = 0, total = 0;
  for (int f = 0; f < frames; ++f) {
    const std::optional<RobotPose> p = reach.randomStart(static_cast<uint64_t>(f));
    const OpticalPose T = sim::opticalPoseOf(robot, *p);
    double t0 = threadCpuSeconds();
    sim::CaptureStats st;
    const pcl::PointCloud<pcl::PointXYZ> cloud = sensor.capture(world, T, noise, &st);
    t_capture.push_back(threadCpuSeconds() - t0);
    t0 = threadCpuSeconds();
    const std::vector<double> r = sensor.trueRanges(world, T);
    t_walk.push_back(threadCpuSeconds() - t0);
    hits += st.hits;
    total += cloud.size();
  }
  const double rays = static_cast<double>(width) * height;
  const double mc = median(t_capture), mw = median(t_walk);
  std::printf(
      "  sensor %dx%d (CPU time): median %.3f ms/frame capture (%.1f Mrays/s), %.3f ms true-range "
      "walk "
      "(%.1f Mrays/s), capture/walk %.2f; %.0f%% of rays hit within max range\n",
      width, height, 1e3 * mc, rays / mc * 1e-6, 1e3 * mw, rays / mw * 1e-6, mc / mw,
      100.0 * hits / std::max<size_t>(1, total));
}

void benchMask(const sim::World& world, const planning::RobotModel& robot, const char* name,
               unsigned threads) {
  sim::ObservableConfig oc;
  oc.num_threads = threads;
  oc.grid.num_threads = threads;
  const sim::SensorConfig sc;
  sim::ObservableStats st;
  const auto t0 = Clock::now();
  const double c0 = processCpuSeconds();
  const sim::ObservableMask m = sim::computeObservable(world, robot, sc, oc, &st);
  const double total = secondsSince(t0), cpu = processCpuSeconds() - c0;
  std::printf(
      "  mask %-6s threads %u: %zu lattice poses, %zu grid poses, %.1f M rays; %.2f s poses + "
      "%.2f s rays = %.2f s wall, %.2f s CPU; %zu cells (%zu free, %zu occupied)\n",
      name, threads, st.lattice_poses, st.grid_poses, st.rays * 1e-6, st.seconds_poses,
      st.seconds_rays, total, cpu, m.size(), m.numFree(), m.numOccupied());
  if (threads != 1) {
    sim::ObservableConfig one = oc;
    one.num_threads = 1;
    one.grid.num_threads = 1;
    sim::ObservableStats st1;
    const double c1 = processCpuSeconds();
    const sim::ObservableMask m1 = sim::computeObservable(world, robot, sc, one, &st1);
    std::printf(
        "  mask %-6s threads 1: %.2f s poses + %.2f s rays, %.2f s CPU; identical to %u threads: "
        "%s\n",
        name, st1.seconds_poses, st1.seconds_rays, processCpuSeconds() - c1, threads,
        m1.cells == m.cells && m1.occupied == m.occupied ? "yes" : "NO");
  }
}
}  // namespace

int main(int argc, char** argv) {
  int frames = 100;
  bool mask = false;
  unsigned threads = 2;
  std::vector<std::string> worlds;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) {
      frames = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--mask") {
      mask = true;
    } else if (a == "--threads" && i + 1 < argc) {
      threads = static_cast<unsigned>(std::max(1, std::atoi(argv[++i])));
    } else if (a == "--world" && i + 1 < argc) {
      worlds.emplace_back(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_sensor [--frames N] [--mask] [--threads T] [--world P]\n");
      return 2;
    }
  }
  if (worlds.empty()) {
    worlds = {std::string(CSQMI_DATA_DIR) + "/worlds/geb079.bt",
              std::string(CSQMI_DATA_DIR) + "/worlds/fr_078_tidyup.bt"};
  }
  for (const std::string& path : worlds) {
    auto t0 = Clock::now();
    const sim::World world = sim::World::load(path);
    const double t_load = secondsSince(t0);
    const auto b = world.bounds();
    std::printf(
        "%s: res %.3f m, grid %lld x %lld x %lld, bounds [%.2f %.2f %.2f]..[%.2f %.2f %.2f], "
        "%zu free, %zu occupied, %zu unknown; loaded in %.2f s\n",
        path.c_str(), world.resolution(), static_cast<long long>(world.dims()[0]),
        static_cast<long long>(world.dims()[1]), static_cast<long long>(world.dims()[2]),
        b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z(),
        world.numFree(), world.numOccupied(),
        world.cells().size() - world.numFree() - world.numOccupied(), t_load);
    const planning::RobotModel ground = planning::RobotModel::ground(0.5);
    sim::PoseGridConfig pg;
    pg.num_threads = threads;
    t0 = Clock::now();
    const sim::ReachablePoses reach(world, ground, pg);
    const double t_reach = secondsSince(t0);
    const std::optional<RobotPose> open = reach.mostOpen();
    std::printf(
        "  ground reachable lattice (%.3f m): %zu of %zu collision-free poses (%.0f m2) in %.2f "
        "s; most open start (%.3f, %.3f), sensor z %.2f\n",
        pg.spacing_m, reach.poses().size(), reach.validPoses().size(),
        reach.poses().size() * pg.spacing_m * pg.spacing_m, t_reach, open ? open->x : 0.0,
        open ? open->y : 0.0, open ? ground.sensorPose(*open).position().z() : 0.0);
    if (reach.empty()) continue;
    benchSensor(world, reach, ground, 160, 120, frames);
    benchSensor(world, reach, ground, 640, 480, std::max(1, frames / 10));
    if (mask) {
      benchMask(world, ground, "ground", threads);
      benchMask(world, planning::RobotModel::aerial(), "aerial", threads);
    }
  }
  return 0;
}
