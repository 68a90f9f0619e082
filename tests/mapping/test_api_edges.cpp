// Edges of the mapping API (issue 10, item 6): keys and points outside the key range, non-finite
// and degenerate poses, NaN log-odds, empty scans, zero and non-unit ray directions, huge boxes.
// Every answer is a hand-worked value or a csqmi::Error naming the argument (docs/api_edges.md).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/map_stats.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/scan_integrator.hpp"

using namespace csqmi;
using namespace csqmi::mapping;
using Catch::Matchers::Contains;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
constexpr float kInff = std::numeric_limits<float>::infinity();
}  // namespace

TEST_CASE("MapConfig rejects resolutions whose inverse is not finite", "[mapping][edges]") {
  MapConfig c;
  c.resolution_m = 0.0;
  CHECK_THROWS_WITH(OccupancyMap(c), Contains("resolution_m"));
  c.resolution_m = kNaN;
  CHECK_THROWS_WITH(OccupancyMap(c), Contains("resolution_m"));
  c.resolution_m = 1e-320;  // denormal: 1 / res overflows to inf, every point would be rejected
  CHECK_THROWS_WITH(OccupancyMap(c), Contains("resolution_m"));
  c.resolution_m = 0.1;
  c.occupancy.prob_hit = kNaN;
  CHECK_THROWS_WITH(OccupancyMap(c), Contains("prob_hit"));
}

TEST_CASE("coordToKey names non-finite and out-of-range points", "[mapping][edges]") {
  OccupancyMap map;
  CHECK_THROWS_WITH(map.coordToKey(Eigen::Vector3d(kNaN, 0, 0)), Contains("is not finite"));
  CHECK_THROWS_WITH(map.coordToKey(Eigen::Vector3d(0, 0, 1e6)),
                    Contains("outside the map's key range"));
  // The last valid cell: x in [(2^20 - 1) * 0.1, 2^20 * 0.1) m; the first invalid one beyond.
  CHECK(map.coordToKey(Eigen::Vector3d((kKeyLimit - 0.5) * 0.1, 0, 0)).x == kKeyLimit - 1);
  CHECK_THROWS_AS(map.coordToKey(Eigen::Vector3d((kKeyLimit + 0.5) * 0.1, 0, 0)), OutOfRange);
  CHECK(map.coordToKey(Eigen::Vector3d(-kKeyLimit * 0.1, 0, 0)).x == -kKeyLimit);
}

TEST_CASE("queries of keys beyond the key range answer unknown, writes throw", "[mapping][edges]") {
  OccupancyMap map;
  map.setLogOdds(VoxelKey(0, 0, 0), 2.0f);
  // 2^21 cells away: would alias onto block (0, 0, 0) in a 21-bit packing.
  const VoxelKey far(2 * kKeyLimit, 0, 0);
  CHECK(map.findLogOdds(far) == nullptr);
  CHECK(map.probability(far) == 0.5);
  CHECK(map.state(far) == CellState::kUnknown);
  OccupancyMap::ConstAccessor acc(map);
  CHECK(acc.findLogOdds(far) == nullptr);
  OccupancyMap::CachedAccessor<4> cached(map);
  CHECK(cached.findLogOdds(far) == nullptr);
  CHECK(!map.findBlock(BlockKey{kKeyLimit, 0, 0}));
  CHECK_THROWS_WITH(map.updateLogOdds(far, 1.0f), Contains("outside the key range"));
  CHECK_THROWS_WITH(map.setLogOdds(far, 1.0f), Contains("outside the key range"));
  OccupancyMap::Accessor w(map);
  CHECK_THROWS_WITH(w.updateLogOdds(far, 1.0f), Contains("outside the key range"));
  map.eraseCell(far);  // nothing stored there: a no-op, the real cell stays
  CHECK(map.numKnown() == 1);
  CHECK(map.probability(VoxelKey(0, 0, 0)) == Approx(1.0 / (1.0 + std::exp(-2.0))).margin(1e-6));
}

TEST_CASE("NaN log-odds updates throw, infinite ones clamp", "[mapping][edges]") {
  OccupancyMap map;
  const VoxelKey k(3, 4, 5);
  CHECK_THROWS_WITH(map.updateLogOdds(k, kNaNf), Contains("delta is NaN"));
  CHECK(map.numKnown() == 0);
  map.integrateHit(k);
  // The write accessor used to store the NaN: the cell became unknown while numKnown() still
  // counted it.
  OccupancyMap::Accessor acc(map);
  CHECK_THROWS_WITH(acc.updateLogOdds(k, kNaNf), Contains("delta is NaN"));
  CHECK_THROWS_WITH(acc.updateLogOdds(VoxelKey(9, 9, 9), kNaNf), Contains("delta is NaN"));
  CHECK(map.numKnown() == 1);
  CHECK(map.isKnown(k));
  CHECK(!map.isKnown(VoxelKey(9, 9, 9)));
  // +-inf clamps to the configured bounds: logOdds(0.971) and logOdds(0.1192).
  CHECK(map.updateLogOdds(k, kInff) == static_cast<float>(logOdds(0.971)));
  CHECK(acc.updateLogOdds(k, -kInff) == static_cast<float>(logOdds(0.1192)));
  CHECK_THROWS_WITH(map.setLogOdds(k, kInff), Contains("not finite"));
  CHECK_THROWS_WITH(map.setLogOdds(k, kNaNf), Contains("not finite"));
  CHECK(map.numKnown() == 1);
  CHECK_THROWS_WITH(map.writeBlock(BlockKey{0, 0, 0}, [](float* c) { c[7] = -kInff; }),
                    Contains("not finite"));
  CHECK(map.numKnown() == 1);
  CHECK_THROWS_AS(map.writeBlock(BlockKey{kKeyLimit, 0, 0}, [](float*) {}), OutOfRange);
}

TEST_CASE("probability helpers at NaN and at the borders", "[mapping][edges]") {
  CHECK(std::isnan(probabilityFromLogOddsF(kNaNf)));
  CHECK(probabilityFromLogOddsF(kInff) == 1.0f);
  CHECK(probabilityFromLogOddsF(-kInff) == 0.0f);
  // A NaN probability has no entropy: NaN, not the 0 bits of a certain cell.
  CHECK(std::isnan(cellEntropyBits(kNaN)));
  CHECK(cellEntropyBits(0.0) == 0.0);
  CHECK(cellEntropyBits(1.0) == 0.0);
  CHECK(cellEntropyBits(0.5) == 1.0);
}

TEST_CASE("castRay names zero, non-unit and non-finite directions and bad ranges",
          "[mapping][edges]") {
  OccupancyMap map;
  const VoxelKey wall(10, 0, 0);
  for (int i = 0; i < 5; ++i) map.integrateHit(wall);
  const Eigen::Vector3d o(0.05, 0.05, 0.05);
  // Hand-worked: the ray along +x enters cell x = 10 at 1.0 - 0.05 m.
  VoxelKey hit;
  const auto t = map.castRay(o, Eigen::Vector3d::UnitX(), 5.0, &hit);
  REQUIRE(t);
  CHECK(*t == Approx(0.95).margin(1e-12));
  CHECK(hit == wall);
  CHECK(!map.castRay(o, Eigen::Vector3d::UnitX(), 0.5));  // the wall is beyond 0.5 m
  CHECK(!map.castRay(o, Eigen::Vector3d::UnitX(), 0.0));  // no range, no cell, no hit
  CHECK_THROWS_WITH(map.castRay(o, Eigen::Vector3d::Zero(), 5.0), Contains("dir"));
  CHECK_THROWS_WITH(map.castRay(o, Eigen::Vector3d(2, 0, 0), 5.0), Contains("unit"));
  CHECK_THROWS_WITH(map.castRay(o, Eigen::Vector3d(kNaN, 0, 0), 5.0), Contains("dir"));
  CHECK_THROWS_WITH(map.castRay(Eigen::Vector3d(kNaN, 0, 0), Eigen::Vector3d::UnitX(), 5.0),
                    Contains("origin"));
  CHECK_THROWS_AS(map.castRay(Eigen::Vector3d(1e6, 0, 0), Eigen::Vector3d::UnitX(), 5.0),
                  OutOfRange);
  CHECK_THROWS_WITH(map.castRay(o, Eigen::Vector3d::UnitX(), kNaN), Contains("max_range_m"));
  // An unlimited range stops at the key range (the wall is hit first here).
  CHECK(*map.castRay(o, Eigen::Vector3d::UnitX(), kInf) == Approx(0.95).margin(1e-12));
  CHECK_THROWS_WITH(map.castBeam(o, Eigen::Vector3d::Zero(), 5.0, [](const BeamCell&) {}),
                    Contains("dir"));
}

TEST_CASE("boxStats over boxes beyond the key range counts the map's cells only",
          "[mapping][edges]") {
  OccupancyMap map;
  map.setLogOdds(VoxelKey(0, 0, 0), 0.0f);       // p = 0.5: 1 bit
  map.setLogOdds(VoxelKey(-5, 7, 100), 100.0f);  // p = 1 in double: 0 bits
  const double h = cellEntropyBits(probabilityFromLogOdds(100.0f));
  // The whole key range: 2^63 cells, all but two unknown (1 bit each). It used to walk every one
  // of its 2^54 blocks.
  const VoxelKey lo(-kKeyLimit, -kKeyLimit, -kKeyLimit),
      hi(kKeyLimit - 1, kKeyLimit - 1, kKeyLimit - 1);
  const RegionStats s = boxStats(map, lo, hi);
  CHECK(s.cells == (size_t{1} << 63));
  CHECK(s.unknown == (size_t{1} << 63) - 2);
  CHECK(s.free == 1);
  CHECK(s.occupied == 1);
  CHECK(s.entropy_bits == Approx(static_cast<double>((size_t{1} << 63) - 2) + 1.0 + h));
  // int32 extremes: clipped to the key range (cells outside it do not exist on this map). The
  // extent used to overflow int32 (undefined behaviour) and the count size_t.
  const VoxelKey imin(INT32_MIN, INT32_MIN, INT32_MIN), imax(INT32_MAX, INT32_MAX, INT32_MAX);
  const RegionStats t = boxStats(map, imin, imax);
  CHECK(t.cells == s.cells);
  CHECK(t.unknown == s.unknown);
  CHECK(t.free == 1);
  // A box wholly outside the key range holds no cell of the map.
  const RegionStats u = boxStats(map, VoxelKey(kKeyLimit, 0, 0), VoxelKey(kKeyLimit + 9, 0, 0));
  CHECK(u.cells == 0);
  CHECK(u.entropy_bits == 0.0);
  CHECK_THROWS_WITH(boxStats(map, VoxelKey(1, 0, 0), VoxelKey(0, 0, 0)), Contains("axis x"));
  // Small box: 2 x 1 x 1 cells, one known (1 bit), one unknown (1 bit).
  const RegionStats v = boxStats(map, VoxelKey(0, 0, 0), VoxelKey(1, 0, 0));
  CHECK(v.cells == 2);
  CHECK(v.unknown == 1);
  CHECK(v.entropy_bits == Approx(2.0));
  // Empty inputs.
  CHECK(regionStats(map, {}).cells == 0);
  CHECK(knownStats(OccupancyMap()).cells == 0);
  VoxelKey a, b;
  CHECK(!OccupancyMap().knownBounds(&a, &b));
}

TEST_CASE("forEachCellInBox clips keys beyond the key range", "[mapping][edges]") {
  OccupancyMap map;
  size_t n = 0;
  map.forEachCellInBox(VoxelKey(kKeyLimit - 2, 0, 0), VoxelKey(INT32_MAX, 0, 0),
                       [&](const VoxelKey& k, CellState s, float) {
                         CHECK(isValidKey(k));
                         CHECK(s == CellState::kUnknown);
                         ++n;
                       });
  CHECK(n == 2);  // kKeyLimit - 2 and kKeyLimit - 1
  n = 0;
  map.forEachCellInBox(VoxelKey(1, 0, 0), VoxelKey(0, 0, 0),
                       [&](const VoxelKey&, CellState, float) { ++n; });
  CHECK(n == 0);  // an empty (inverted) box
}

TEST_CASE("ScanIntegrator rejects degenerate poses and bad configs, empty scans change nothing",
          "[mapping][edges]") {
  OccupancyMap map;
  ScanIntegrator integ(map, IntegratorConfig{});
  const std::vector<Eigen::Vector3f> pts = {{1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}};
  // A zero rotation used to map every point onto the sensor origin: one hit cell at the sensor,
  // no error.
  Pose zero = Pose::Identity();
  zero.linear().setZero();
  CHECK_THROWS_WITH(integ.integrate(pts, zero), Contains("T_W_S") && Contains("rotation"));
  Pose scaled = Pose::Identity();
  scaled.linear() *= 3.0;
  CHECK_THROWS_WITH(integ.integrate(pts, scaled), Contains("rotation"));
  Pose nan = Pose::Identity();
  nan.translation().y() = kNaN;
  CHECK_THROWS_WITH(integ.integrate(pts, nan), Contains("T_W_S is not finite"));
  Pose far = Pose::Identity();
  far.translation().x() = 1e7;
  CHECK_THROWS_WITH(integ.integrate(pts, far), Contains("sensor origin"));
  CHECK(map.numKnown() == 0);
  CHECK(map.version() == 0);
  // Empty and all-NaN scans: counted, nothing written.
  const ScanStats e = integ.integrate(std::vector<Eigen::Vector3f>{}, Pose::Identity());
  CHECK(e.points_in == 0);
  CHECK(e.points_used == 0);
  const std::vector<Eigen::Vector3f> nans(3, Eigen::Vector3f::Constant(kNaNf));
  const ScanStats n = integ.integrate(nans, Pose::Identity());
  CHECK(n.dropped_nonfinite == 3);
  CHECK(n.points_used == 0);
  CHECK(map.numKnown() == 0);
  CHECK_THROWS_WITH(integ.integrate(nullptr, 5, 3, Pose::Identity()), Contains("null point"));
  CHECK_THROWS_WITH(integ.integrate(pts.front().data(), 1, 2, Pose::Identity()),
                    Contains("stride"));
  IntegratorConfig bad;
  bad.min_range_m = kNaN;
  CHECK_THROWS_WITH(ScanIntegrator(map, bad), Contains("min_range_m"));
  bad = IntegratorConfig{};
  bad.max_range_m = kInf;
  CHECK_THROWS_WITH(ScanIntegrator(map, bad), Contains("max_range_m"));
  bad = IntegratorConfig{};
  bad.num_threads = 100000;  // OpenMP crashes when asked for that many threads
  CHECK_THROWS_WITH(ScanIntegrator(map, bad), Contains("num_threads"));
  bad = IntegratorConfig{};
  bad.min_range_m = 5.0;  // above the 4.5 m max range
  CHECK_THROWS_WITH(ScanIntegrator(map, bad), Contains("min_range_m must be below max_range_m"));
}
