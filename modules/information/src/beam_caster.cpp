#include "csqmi/information/beam_caster.hpp"

#include "beam_walk.hpp"

namespace csqmi::information {

size_t castBeamCells(const mapping::OccupancyMap& map, mapping::OccupancyMap::ConstAccessor& acc,
                     const Eigen::Vector3d& W_origin, const Eigen::Vector3d& W_dir, double z_max_m,
                     CastBeam* out, double stop_below_pass) {
  out->clear();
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
