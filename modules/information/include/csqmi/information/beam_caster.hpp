#pragma once
/// @file Casting the beams of a sensor through an OccupancyMap into beam-model cells.
///
/// Hit placement: a cell's range r_i is the midpoint of the beam's chord through the cell,
/// (t_enter + t_exit) / 2, with t_exit capped at z_max. Cells are those whose entry distance is
/// below z_max (mapping::forEachBeamCell), the sensor's own cell first.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "csqmi/information/beam_model.hpp"
#include "csqmi/mapping/occupancy_map.hpp"

namespace csqmi::information {

/// The cells of one cast beam: `cells[i]` for the beam model, `keys[i]` = mapping::packKey of the
/// same cell (for Alg. 1's AnyHit map).
struct CastBeam {
  std::vector<BeamSample> cells;
  std::vector<uint64_t> keys;
  void clear() {
    cells.clear();
    keys.clear();
  }
};

/// Casts a ray from `W_origin` along the unit vector `W_dir` up to `z_max_m` through `map`,
/// filling `out` (cleared first; keeps its capacity, so a reused CastBeam does not allocate).
/// `stop_below_pass` > 0 ends the cast once the probability that the ray got this far,
/// prod (1 - o_i), is below it. The accessor carries the block cache across calls; use one per
/// thread. Returns the number of cells (0 when z_max_m <= 0). Throws InvalidArgument unless W_dir
/// is a finite unit vector, W_origin finite and z_max_m not NaN; OutOfRange when W_origin is
/// outside the map's key range.
size_t castBeamCells(const mapping::OccupancyMap& map, mapping::OccupancyMap::ConstAccessor& acc,
                     const Eigen::Vector3d& W_origin, const Eigen::Vector3d& W_dir, double z_max_m,
                     CastBeam* out, double stop_below_pass = 0.0);

}  // namespace csqmi::information
