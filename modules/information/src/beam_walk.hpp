#pragma once
// Private: the one beam cast of the information module (castBeamCells and ActionEvaluator).
#include <Eigen/Core>

#include "csqmi/mapping/occupancy.hpp"
#include "csqmi/mapping/ray_traversal.hpp"

namespace csqmi::information::detail {

/// Walks the cells a ray from `W_origin` along the unit vector `W_dir` crosses while the entry
/// distance is below `z_max_m` (mapping::BeamWalker), skipping the sensor's own cell when
/// `skip_first`, and calls visit(const VoxelKey& key, double range_m, double occupancy) for each;
/// visit returns false to stop. range_m is the midpoint of the chord through the cell
/// (beam_caster.hpp), occupancy the cell's probability, 0.5 for an unknown cell (the uniform
/// prior, Charrow et al. 2015, Sect. II). `reader` is any accessor with
/// findLogOdds(const VoxelKey&) -> const float* (nullptr = unknown).
///
/// The probability is the double logistic with a memo of the last conversion: imported and
/// well-observed maps hold long runs of identical (clamped) log-odds, and the sigmoid costs an
/// exp. Returns the number of cells visited.
template <class Reader, class Visit>
inline size_t walkBeamCells(Reader& reader, double resolution_m, const Eigen::Vector3d& W_origin,
                            const Eigen::Vector3d& W_dir, double z_max_m, bool skip_first,
                            Visit&& visit) {
  float last_lo = 0.0f;
  double last_p = 0.5;
  size_t n = 0;
  mapping::BeamWalker walker;
  bool more = walker.start(W_origin, W_dir, z_max_m, resolution_m);
  if (more && skip_first) more = walker.advance();
  for (; more; more = walker.advance()) {
    const mapping::VoxelKey& k = walker.key();
    const float* lo = reader.findLogOdds(k);
    double o = 0.5;
    if (lo != nullptr) {
      if (*lo != last_lo) {
        last_lo = *lo;
        last_p = mapping::probabilityFromLogOdds(*lo);
      }
      o = last_p;
    }
    ++n;
    if (!visit(k, 0.5 * (walker.tEnter() + walker.tExit()), o)) break;
  }
  return n;
}

}  // namespace csqmi::information::detail
