#include "csqmi/information/beam_caster.hpp"

#include <cmath>

#include "beam_walk.hpp"
#include "csqmi/core/error.hpp"

namespace csqmi::information {

size_t castBeamCells(const mapping::OccupancyMap& map, mapping::OccupancyMap::ConstAccessor& acc,
                     const Eigen::Vector3d& W_origin, const Eigen::Vector3d& W_dir, double z_max_m,
                     CastBeam* out, double stop_below_pass) {
  out->clear();
  // The walker visits nothing for these (or, for a zero direction, the origin's cell with a
  // chord of length z_max): answers that looked like "an empty or a one-cell beam".
  if (!W_dir.allFinite() || !(std::abs(W_dir.norm() - 1.0) <= 1e-6)) {
    throw InvalidArgument("castBeamCells: W_dir must be a finite unit vector");
  }
  if (!W_origin.allFinite()) throw InvalidArgument("castBeamCells: W_origin is not finite");
  if (std::isnan(z_max_m)) throw InvalidArgument("castBeamCells: z_max_m is NaN");
  mapping::VoxelKey origin_key;
  if (!map.coordToKeyChecked(W_origin, &origin_key)) {
    throw OutOfRange("castBeamCells: W_origin is outside the map's key range");
  }
  double pass = 1.0;
  detail::walkBeamCells(acc, map.resolution(), W_origin, W_dir, z_max_m, false,
                        [&](const mapping::VoxelKey& k, double range_m, double o) {
                          out->cells.push_back(BeamSample{range_m, o});
                          out->keys.push_back(mapping::packKey(k));
                          pass *= 1.0 - o;
                          return !(pass < stop_below_pass || !(pass > 0.0));
                        });
  return out->cells.size();
}

}  // namespace csqmi::information
