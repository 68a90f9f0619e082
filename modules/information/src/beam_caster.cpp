#include "csqmi/information/beam_caster.hpp"

#include "csqmi/mapping/occupancy.hpp"
#include "csqmi/mapping/ray_traversal.hpp"

namespace csqmi::information {

size_t castBeamCells(const mapping::OccupancyMap& map, mapping::OccupancyMap::ConstAccessor& acc,
                     const Eigen::Vector3d& W_origin, const Eigen::Vector3d& W_dir, double z_max_m,
                     CastBeam* out, double stop_below_pass) {
  out->clear();
  // Memo of the last log-odds -> probability conversion: imported and well-observed maps hold
  // long runs of identical (clamped) log-odds, and the sigmoid costs an exp.
  float last_lo = 0.0f;
  double last_p = 0.5;
  double pass = 1.0;
  mapping::BeamWalker walker;
  for (bool more = walker.start(W_origin, W_dir, z_max_m, map.resolution()); more;
       more = walker.advance()) {
    const mapping::VoxelKey& k = walker.key();
    const float* lo = acc.findLogOdds(k);
    double o = 0.5;  // unknown: the uniform prior (Charrow et al. 2015, Sect. II)
    if (lo != nullptr) {
      if (*lo != last_lo) {
        last_lo = *lo;
        last_p = mapping::probabilityFromLogOdds(*lo);
      }
      o = last_p;
    }
    out->cells.push_back(BeamSample{0.5 * (walker.tEnter() + walker.tExit()), o});
    out->keys.push_back(mapping::packKey(k));
    pass *= 1.0 - o;
    if (pass < stop_below_pass || !(pass > 0.0)) break;
  }
  return out->cells.size();
}

}  // namespace csqmi::information
