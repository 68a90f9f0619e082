// Scan integration against an independent reference: a std::map of cells updated per scan with
// OctoMap's insertPointCloud rules (free set minus occupied set, each cell once per scan), built
// from the traversal (itself checked against brute force in test_ray_traversal.cpp).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/scan_integrator.hpp"
#include "test_support.hpp"

using namespace csqmi::mapping;
using Eigen::Vector3d;
using Eigen::Vector3f;

namespace {

struct Reference {
  double res;
  LogOddsParams lo{OccupancyParams{}};
  std::map<VoxelKey, float> cells;

  void insert(const std::vector<Vector3f>& S_pts, const csqmi::Pose& T, double max_range,
              double min_range, bool discretize) {
    const Vector3d o = T.translation();
    VoxelKey ko;
    REQUIRE(coordToKeyChecked(o, 1.0 / res, &ko));
    std::set<VoxelKey> free_cells, occ_cells, endpoints;
    for (const Vector3f& s : S_pts) {
      if (!s.allFinite()) continue;
      Vector3d p = T * s.cast<double>();
      if (discretize) {
        VoxelKey k;
        REQUIRE(coordToKeyChecked(p, 1.0 / res, &k));
        if (!endpoints.insert(k).second) continue;
        p = keyToCenter(k, res);
      }
      const double d = (p - o).norm();
      if (d < min_range) continue;
      const bool hit = !(max_range > 0 && d > max_range);
      const Vector3d e = hit ? p : Vector3d(o + (p - o) * (max_range / d));
      VoxelKey ke;
      REQUIRE(coordToKeyChecked(e, 1.0 / res, &ke));
      forEachSegmentKey(o, e, ko, ke, res, [&](const VoxelKey& k) { free_cells.insert(k); });
      if (hit) occ_cells.insert(ke);
    }
    for (const VoxelKey& k : free_cells) {
      if (!occ_cells.count(k)) update(k, lo.miss);
    }
    for (const VoxelKey& k : occ_cells) update(k, lo.hit);
  }
  void update(const VoxelKey& k, float d) {
    float& v = cells.emplace(k, 0.0f).first->second;
    v = std::min(std::max(v + d, lo.min), lo.max);
  }
};

void requireSame(const OccupancyMap& map, const Reference& ref) {
  REQUIRE(map.numKnown() == ref.cells.size());
  for (const auto& [k, v] : ref.cells) {
    const auto got = map.logOdds(k);
    REQUIRE(got.has_value());
    REQUIRE(*got == v);
  }
}

std::vector<Vector3f> randomScan(std::mt19937_64& g, int n, double spread) {
  std::vector<Vector3f> pts;
  for (int i = 0; i < n; ++i) {
    pts.emplace_back(static_cast<float>(csqmi::test::uniform(g, 0.3, spread)),
                     static_cast<float>(csqmi::test::uniform(g, -spread, spread)),
                     static_cast<float>(csqmi::test::uniform(g, -spread / 2, spread / 2)));
  }
  return pts;
}

}  // namespace

TEST_CASE("many rays through one cell change it once per scan, and a hit wins over a miss") {
  OccupancyMap map;
  ScanIntegrator integ(map, IntegratorConfig{});
  // 50 rays along +x from the cell centre (0.05, 0.05, 0.05) ending in cell x = 10, plus one ray
  // ending in cell x = 5, which the others pass through.
  std::vector<Vector3f> pts(50, Vector3f(1.0f, 0.0f, 0.0f));
  pts.emplace_back(0.5f, 0.0f, 0.0f);
  const auto T = csqmi::makePose(Vector3d(0.05, 0.05, 0.05), Eigen::Quaterniond::Identity());
  const ScanStats st = integ.integrate(pts, T);
  const LogOddsParams lo(OccupancyParams{});
  CHECK(st.points_used == 51);
  CHECK(*map.logOdds(VoxelKey(3, 0, 0)) == lo.miss);  // once, not 51 times
  CHECK(*map.logOdds(VoxelKey(5, 0, 0)) == lo.hit);   // hit wins over 50 misses
  CHECK(*map.logOdds(VoxelKey(10, 0, 0)) == lo.hit);
  CHECK(st.cells_occupied == 2);
  CHECK(st.cells_free == 9);  // cells 0..9 except 5
}

TEST_CASE("integration matches the reference over 12 scans, default and discretize") {
  for (bool discretize : {false, true}) {
    for (double max_range : {-1.0, 2.5}) {
      auto& g = csqmi::test::rng();
      OccupancyMap map(MapConfig{0.1, {}});
      IntegratorConfig cfg;
      cfg.discretize = discretize;
      cfg.max_range_m = max_range;
      cfg.min_range_m = 0.35;
      ScanIntegrator integ(map, cfg);
      Reference ref{0.1};
      for (int scan = 0; scan < 12; ++scan) {
        // Overlapping scans from nearby origins so cells are revisited across scans.
        const auto T =
            csqmi::makePose(Vector3d(0.1 * scan, 0.03 * scan, -0.02 * scan),
                            Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * scan, Vector3d::UnitZ())));
        const auto pts = randomScan(g, 3000, 3.0);
        integ.integrate(pts, T);
        ref.insert(pts, T, max_range, 0.35, discretize);
        INFO("discretize " << discretize << " max_range " << max_range << " scan " << scan);
        requireSame(map, ref);
      }
    }
  }
}

TEST_CASE("a scan spanning a huge box takes the sparse scratch path with the same result") {
  auto& g = csqmi::test::rng();
  OccupancyMap map(MapConfig{0.1, {}});
  ScanIntegrator integ(map, IntegratorConfig{});
  Reference ref{0.1};
  // Points 400 m apart: the bounding box is far beyond the dense scratch limit.
  std::vector<Vector3f> pts = randomScan(g, 200, 2.0);
  pts.emplace_back(200.0f, 0.0f, 0.0f);
  pts.emplace_back(-150.0f, 180.0f, 40.0f);
  for (int scan = 0; scan < 3; ++scan) {
    const auto T = csqmi::makePose(Vector3d(0.0, 0.1 * scan, 0.0), Eigen::Quaterniond::Identity());
    integ.integrate(pts, T);
    ref.insert(pts, T, -1.0, 0.0, false);
    requireSame(map, ref);
  }
}

TEST_CASE("non-finite points and points nearer than min range are dropped and counted") {
  OccupancyMap map;
  IntegratorConfig cfg;
  cfg.min_range_m = 0.5;
  cfg.max_range_m = 2.0;
  ScanIntegrator integ(map, cfg);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<Vector3f> pts = {{nan, 0, 0}, {0, inf, 0}, {0.1f, 0, 0}, {1.0f, 0, 0}, {5.0f, 0, 0}};
  const ScanStats st = integ.integrate(pts, csqmi::Pose::Identity());
  CHECK(st.points_in == 5);
  CHECK(st.dropped_nonfinite == 2);
  CHECK(st.dropped_min_range == 1);
  CHECK(st.truncated_max_range == 1);
  CHECK(st.points_used == 2);
  // The 5 m point clears up to 2 m (cells 0..19 along +x) and marks no hit at 5 m or 2 m.
  CHECK(map.state(VoxelKey(15, 0, 0)) == CellState::kFree);
  CHECK(map.state(VoxelKey(20, 0, 0)) == CellState::kUnknown);
  CHECK(map.state(VoxelKey(50, 0, 0)) == CellState::kUnknown);
  CHECK(map.state(VoxelKey(10, 0, 0)) == CellState::kOccupied);
}

TEST_CASE("out-of-range points and bad poses are rejected and leave the map unchanged") {
  OccupancyMap map;
  ScanIntegrator integ(map, IntegratorConfig{});
  std::vector<Vector3f> pts = {{1, 0, 0}, {1e6f, 0, 0}};
  CHECK_THROWS_WITH(integ.integrate(pts, csqmi::Pose::Identity()),
                    Catch::Contains("point 1") && Catch::Contains("outside"));
  CHECK(map.numKnown() == 0);
  csqmi::Pose bad = csqmi::Pose::Identity();
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(integ.integrate(pts, bad), csqmi::InvalidArgument);
  csqmi::Pose far = csqmi::Pose::Identity();
  far.translation().x() = 1e7;
  CHECK_THROWS_WITH(integ.integrate(pts, far), Catch::Contains("sensor origin"));
  CHECK(map.numKnown() == 0);
  IntegratorConfig badcfg;
  badcfg.min_range_m = -1;
  CHECK_THROWS_WITH(ScanIntegrator(map, badcfg), Catch::Contains("min_range_m"));
}

TEST_CASE("strided input (PCL-like point structs) and changed-cell recording") {
  struct PointXYZI {
    float x, y, z, pad, intensity, pad2[3];
  };
  std::vector<PointXYZI> pts = {{1, 0, 0, 1, 7, {}}, {0, 1, 0, 1, 8, {}}};
  OccupancyMap map;
  IntegratorConfig cfg;
  cfg.record_changed_cells = true;
  ScanIntegrator integ(map, cfg);
  const ScanStats st = integ.integrate(&pts[0].x, pts.size(), sizeof(PointXYZI) / sizeof(float),
                                       csqmi::Pose::Identity());
  CHECK(st.points_used == 2);
  CHECK(map.state(VoxelKey(10, 0, 0)) == CellState::kOccupied);
  CHECK(map.state(VoxelKey(0, 10, 0)) == CellState::kOccupied);
  CHECK(integ.changedCells().size() == map.numKnown());
  std::set<VoxelKey> changed(integ.changedCells().begin(), integ.changedCells().end());
  CHECK(changed.size() == map.numKnown());
  CHECK(changed.count(VoxelKey(10, 0, 0)) == 1);
}

TEST_CASE("ray casting on two threads gives the same map as the reference") {
  auto& g = csqmi::test::rng();
  OccupancyMap map(MapConfig{0.1, {}});
  IntegratorConfig cfg;
  cfg.max_range_m = 3.0;
  cfg.num_threads = 2;
  ScanIntegrator integ(map, cfg);
  Reference ref{0.1};
  for (int scan = 0; scan < 3; ++scan) {
    const auto T = csqmi::makePose(Vector3d(0.05 * scan, 0.0, 0.0), Eigen::Quaterniond::Identity());
    const auto pts = randomScan(g, 60000, 3.5);  // above the single-thread cut-off
    integ.integrate(pts, T);
    ref.insert(pts, T, 3.0, 0.0, false);
    requireSame(map, ref);
  }
}
