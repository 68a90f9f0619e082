#include "csqmi/mapping/occupancy.hpp"

#include <cmath>

#include "csqmi/core/validate.hpp"
#include "csqmi/mapping/occupancy_map.hpp"

namespace csqmi::mapping {

void OccupancyParams::validate() const {
  Validator v("occupancy parameters");
  v.requireOpenInterval(prob_hit, 0.5, 1.0, "prob_hit");
  v.requireOpenInterval(prob_miss, 0.0, 0.5, "prob_miss");
  v.requireOpenInterval(clamp_min, 0.0, 1.0, "clamp_min");
  v.requireOpenInterval(clamp_max, 0.0, 1.0, "clamp_max");
  v.requireOpenInterval(occupied_threshold, 0.0, 1.0, "occupied_threshold");
  if (v.ok()) {
    v.check(clamp_min < occupied_threshold, "clamp_min",
            "must be below occupied_threshold (" + std::to_string(occupied_threshold) + ")");
    v.check(occupied_threshold < clamp_max, "clamp_max",
            "must be above occupied_threshold (" + std::to_string(occupied_threshold) + ")");
  }
  v.throwIfInvalid();
}

void MapConfig::validate() const {
  Validator v("map config");
  v.requirePositive(resolution_m, "resolution_m");
  v.check(!(resolution_m > 0.0) || std::isfinite(1.0 / resolution_m), "resolution_m",
          "is too small (its inverse is not finite)");
  v.throwIfInvalid();
  occupancy.validate();
}

}  // namespace csqmi::mapping
