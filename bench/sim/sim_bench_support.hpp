#pragma once
/// @file What the exploration benchmarks (bench_exploration, soak_explore) share: the observable
/// mask of a world for a configuration, from the cache, at the map's resolution.
#include <cmath>
#include <cstdlib>
#include <string>

#include "csqmi/sim/exploration.hpp"
#include "csqmi/sim/observable.hpp"
#include "csqmi/sim/world.hpp"

namespace csqmi::bench {

/// ~/.cache/csqmi (as the CLI's default), /tmp/.cache/csqmi without HOME.
inline std::string defaultObservableCache() {
  const char* home = std::getenv("HOME");
  return std::string(home ? home : "/tmp") + "/.cache/csqmi";
}

/// The observable mask of `world` for the robot and camera of `config` (ground robots: sensor
/// poses on the floor at z = 0, as `csqmi explore`), loaded from or saved to `cache`, at the
/// configuration's map resolution.
inline sim::ObservableMask observableFor(const sim::World& world,
                                         const sim::ExplorationConfig& config,
                                         const std::string& cache) {
  sim::ObservableConfig oc;
  if (config.planner.robot.kind == planning::RobotKind::kGround) oc.grid.ground_base_z_m = 0.0;
  sim::ObservableMask mask =
      sim::loadOrComputeObservable(world, config.planner.robot, config.camera, oc, cache);
  if (std::abs(mask.resolution_m - config.map_resolution_m) > 1e-9)
    mask = mask.atResolution(config.map_resolution_m);
  return mask;
}

}  // namespace csqmi::bench
