#include <catch2/catch.hpp>
#include <cmath>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/map_stats.hpp"

using namespace csqmi::mapping;

TEST_CASE("cell entropy in bits: closed forms") {
  CHECK(cellEntropyBits(0.5) == Approx(1.0));
  CHECK(cellEntropyBits(0.0) == 0.0);
  CHECK(cellEntropyBits(1.0) == 0.0);
  // H(0.25) = 0.25*2 + 0.75*log2(4/3) = 0.811278...
  CHECK(cellEntropyBits(0.25) == Approx(0.8112781244591328));
}

TEST_CASE("box and region statistics count unknown cells as one bit") {
  OccupancyMap map;
  const float l_occ = static_cast<float>(logOdds(0.9));
  const float l_free = static_cast<float>(logOdds(0.2));
  map.setLogOdds(VoxelKey(0, 0, 0), l_occ);
  map.setLogOdds(VoxelKey(1, 0, 0), l_free);
  map.setLogOdds(VoxelKey(9, 9, 9), l_free);  // outside the box below
  const RegionStats s = boxStats(map, VoxelKey(0, 0, 0), VoxelKey(2, 1, 0));  // 3 x 2 x 1 cells
  CHECK(s.cells == 6);
  CHECK(s.occupied == 1);
  CHECK(s.free == 1);
  CHECK(s.unknown == 4);
  const double h_expected = 4.0 + cellEntropyBits(0.9) + cellEntropyBits(0.2);
  CHECK(s.entropy_bits == Approx(h_expected).epsilon(1e-6));

  const RegionStats r = regionStats(map, {VoxelKey(0, 0, 0), VoxelKey(5, 5, 5), VoxelKey(9, 9, 9)});
  CHECK(r.cells == 3);
  CHECK(r.unknown == 1);
  CHECK(r.entropy_bits == Approx(1.0 + cellEntropyBits(0.9) + cellEntropyBits(0.2)).epsilon(1e-6));

  const RegionStats k = knownStats(map);
  CHECK(k.cells == 3);
  CHECK(k.unknown == 0);
  CHECK(k.free == 2);
  CHECK_THROWS_AS(boxStats(map, VoxelKey(1, 0, 0), VoxelKey(0, 0, 0)), csqmi::InvalidArgument);
}

TEST_CASE("box statistics across block borders and negative keys match a cell-by-cell sum") {
  OccupancyMap map;
  for (int x = -13; x < 13; ++x)
    for (int y = -9; y < 4; ++y) map.setLogOdds(VoxelKey(x, y, (x * y) % 5), 0.1f * (x % 7));
  const VoxelKey lo(-10, -7, -3), hi(11, 2, 4);
  double h = 0;
  size_t known = 0;
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        const auto v = map.logOdds(VoxelKey(x, y, z));
        if (v) {
          ++known;
          h += cellEntropyBits(probabilityFromLogOdds(*v));
        } else {
          h += 1.0;
        }
      }
  const RegionStats s = boxStats(map, lo, hi);
  CHECK(s.cells - s.unknown == known);
  CHECK(s.entropy_bits == Approx(h).epsilon(1e-9));
}
