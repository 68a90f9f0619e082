#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "test_support.hpp"

using namespace csqmi::mapping;

TEST_CASE("keys follow OctoMap alignment: cell i spans i*res up to (i+1)*res") {
  OccupancyMap map(MapConfig{0.1, {}});
  // Hand-worked cases, negative coordinates included.
  CHECK(map.coordToKey({0.0, 0.0, 0.0}) == VoxelKey(0, 0, 0));
  CHECK(map.coordToKey({0.05, -0.05, 0.1999}) == VoxelKey(0, -1, 1));
  CHECK(map.coordToKey({-0.1, -0.10001, 0.3}) == VoxelKey(-1, -2, 3));
  CHECK(map.coordToKey({-1e-9, 1e-9, 12.34}) == VoxelKey(-1, 0, 123));
  const Eigen::Vector3d c = map.keyToCenter(VoxelKey(-1, 2, -3));
  CHECK(c.x() == Approx(-0.05));
  CHECK(c.y() == Approx(0.25));
  CHECK(c.z() == Approx(-0.25));
}

TEST_CASE("key <-> centre round trips, and points inside a cell map to it") {
  auto& g = csqmi::test::rng();
  for (double res : {0.05, 0.08, 0.1, 0.25}) {
    OccupancyMap map(MapConfig{res, {}});
    for (int i = 0; i < 5000; ++i) {
      const VoxelKey k(static_cast<int32_t>(csqmi::test::uniform(g, -50000, 50000)),
                       static_cast<int32_t>(csqmi::test::uniform(g, -50000, 50000)),
                       static_cast<int32_t>(csqmi::test::uniform(g, -500, 500)));
      REQUIRE(map.coordToKey(map.keyToCenter(k)) == k);
      // Any point strictly inside the cell (away from the borders by 1e-6 of a cell).
      const Eigen::Vector3d p =
          keyToMinCorner(k, res) + res * Eigen::Vector3d(csqmi::test::uniform(g, 1e-6, 1 - 1e-6),
                                                         csqmi::test::uniform(g, 1e-6, 1 - 1e-6),
                                                         csqmi::test::uniform(g, 1e-6, 1 - 1e-6));
      REQUIRE(map.coordToKey(p) == k);
    }
  }
}

TEST_CASE("cell boundaries belong to the upper cell") {
  OccupancyMap map(MapConfig{0.5, {}});  // 0.5 is exact in binary: borders are exact
  CHECK(map.coordToKey({0.5, 1.0, -0.5}) == VoxelKey(1, 2, -1));
  CHECK(map.coordToKey({std::nextafter(0.5, 0.0), 0, 0}).x == 0);
  CHECK(map.coordToKey({-std::nextafter(0.0, 1.0), 0, 0}).x == -1);
}

TEST_CASE("packKey is a bijection on valid keys and block helpers agree with keys") {
  auto& g = csqmi::test::rng();
  for (int i = 0; i < 10000; ++i) {
    const VoxelKey k(static_cast<int32_t>(csqmi::test::uniform(g, -kKeyLimit, kKeyLimit)),
                     static_cast<int32_t>(csqmi::test::uniform(g, -kKeyLimit, kKeyLimit)),
                     static_cast<int32_t>(csqmi::test::uniform(g, -kKeyLimit, kKeyLimit)));
    REQUIRE(unpackKey(packKey(k)) == k);
    const BlockKey b = blockOf(k);
    // Floor division by 8 (also for negatives), checked independently.
    REQUIRE(b.x == static_cast<int32_t>(std::floor(k.x / 8.0)));
    REQUIRE(keyOf(b, cellIndexInBlock(k)) == k);
  }
}

TEST_CASE("coordinates outside the key range or not finite are rejected clearly") {
  OccupancyMap map(MapConfig{0.1, {}});
  VoxelKey k;
  CHECK_FALSE(map.coordToKeyChecked({1e6, 0, 0}, &k));  // > 2^20 * 0.1 m
  CHECK(map.coordToKeyChecked({104857.0, 0, 0}, &k));
  CHECK_FALSE(map.coordToKeyChecked({-104858.0, 0, 0}, &k));
  CHECK_THROWS_WITH(map.coordToKey({2e5, 1, 2}),
                    Catch::Contains("outside the map's key range") && Catch::Contains("200000"));
  CHECK_THROWS_AS(map.coordToKey({std::numeric_limits<double>::quiet_NaN(), 0, 0}),
                  csqmi::OutOfRange);
  CHECK_THROWS_AS(map.updateLogOdds(VoxelKey(kKeyLimit, 0, 0), 1.0f), csqmi::OutOfRange);
}

TEST_CASE("invalid resolutions and occupancy parameters are rejected with the field named") {
  CHECK_THROWS_WITH(OccupancyMap(MapConfig{0.0, {}}), Catch::Contains("resolution_m"));
  CHECK_THROWS_WITH(OccupancyMap(MapConfig{-0.1, {}}), Catch::Contains("resolution_m"));
  CHECK_THROWS_AS(OccupancyMap(MapConfig{std::numeric_limits<double>::quiet_NaN(), {}}),
                  csqmi::InvalidArgument);
  OccupancyParams p;
  p.prob_hit = 0.4;
  CHECK_THROWS_WITH(OccupancyMap(MapConfig{0.1, p}), Catch::Contains("prob_hit"));
  p = OccupancyParams{};
  p.clamp_min = 0.6;
  CHECK_THROWS_WITH(OccupancyMap(MapConfig{0.1, p}), Catch::Contains("clamp_min"));
}
