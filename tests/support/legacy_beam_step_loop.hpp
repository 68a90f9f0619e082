#pragma once
// The step loop mapping::forEachBeamCell used before BeamWalker (Amanatides & Woo with an if-chain
// axis choice, as of commit 1155ba3). Kept in one place for two users: the test that BeamWalker is
// bit-identical to it (tests/information) and bench_information --traversal-ab, which times the two
// in the same process.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "csqmi/mapping/ray_traversal.hpp"

namespace csqmi::test::legacy {

/// Visits visit(key, t_enter, t_exit) like mapping::forEachBeamCell; returns the cells visited.
template <class F>
int64_t forEachBeamCell(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range,
                        double resolution, F&& visit) {
  namespace mp = csqmi::mapping;
  mp::VoxelKey k;
  if (!(max_range > 0.0) || !mp::coordToKeyChecked(origin, 1.0 / resolution, &k) ||
      !dir.allFinite()) {
    return 0;
  }
  int step[3];
  double t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    if (dir[i] > 0.0) {
      step[i] = 1;
      t_max[i] = ((k[i] + 1.0) * resolution - origin[i]) / dir[i];
      t_delta[i] = resolution / dir[i];
    } else if (dir[i] < 0.0) {
      step[i] = -1;
      t_max[i] = (k[i] * resolution - origin[i]) / dir[i];
      t_delta[i] = -resolution / dir[i];
    } else {
      step[i] = 0;
      t_max[i] = t_delta[i] = std::numeric_limits<double>::infinity();
    }
    if (t_max[i] < 0.0) t_max[i] = 0.0;
  }
  double t_enter = 0.0;
  int64_t count = 0;
  while (t_enter < max_range) {
    const int dim =
        t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    ++count;
    if (!mp::detail::invokeContinue(visit, static_cast<const mp::VoxelKey&>(k), t_enter,
                                    std::min(t_max[dim], max_range))) {
      break;
    }
    if (!std::isfinite(t_max[dim])) break;
    t_enter = t_max[dim];
    k[dim] += step[dim];
    if (k[dim] < -mp::kKeyLimit || k[dim] >= mp::kKeyLimit) break;
    t_max[dim] += t_delta[dim];
  }
  return count;
}

}  // namespace csqmi::test::legacy
