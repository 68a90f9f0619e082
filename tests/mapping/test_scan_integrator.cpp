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
    std::vector<Vector3d> W_pts;
    for (const Vector3f& s : S_pts) {
      W_pts.push_back(s.allFinite() ? Vector3d(T * s.cast<double>())
                                    : Vector3d::Constant(std::nan("")));
    }
    insertWorld(W_pts, T.translation(), max_range, min_range, discretize);
  }
  // Points in the world frame (NaN: dropped), rays from `o`.
  void insertWorld(const std::vector<Vector3d>& W_pts, const Vector3d& o, double max_range,
                   double min_range, bool discretize) {
    VoxelKey ko;
    REQUIRE(coordToKeyChecked(o, 1.0 / res, &ko));
    std::set<VoxelKey> free_cells, occ_cells, endpoints;
    for (Vector3d p : W_pts) {
      if (!p.allFinite()) continue;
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

TEST_CASE("world-frame points from an origin (integrateWorld) match the reference") {
  for (bool discretize : {false, true}) {
    auto& g = csqmi::test::rng();
    OccupancyMap map(MapConfig{0.1, {}});
    IntegratorConfig cfg;
    cfg.discretize = discretize;
    cfg.max_range_m = 2.5;
    ScanIntegrator integ(map, cfg);
    Reference ref{0.1};
    for (int scan = 0; scan < 8; ++scan) {
      // Origins off the 0.05 m lattice of cell centres: no discretized end lies at exactly
      // max range, where the reference (norm) and the integrator (squared norm) may round apart.
      const Vector3d o(1.0 + 0.1234 * scan, -2.0 + 0.0711 * scan, 0.5 - 0.0317 * scan);
      std::vector<Vector3f> W = randomScan(g, 3000, 3.0);
      for (Vector3f& p : W) p += o.cast<float>();
      W[7] = Vector3f(std::nanf(""), 0.f, 0.f);  // dropped and counted
      std::vector<Vector3d> Wd;
      for (const Vector3f& p : W) Wd.push_back(p.cast<double>());
      const ScanStats st = integ.integrateWorld(W.front().data(), W.size(), 3, o);
      CHECK(st.points_in == W.size());
      CHECK(st.dropped_nonfinite == 1);
      ref.insertWorld(Wd, o, 2.5, 0.0, discretize);
      INFO("discretize " << discretize << " scan " << scan);
      requireSame(map, ref);
    }
    const float p[3] = {0.f, 0.f, 0.f};
    CHECK_THROWS_AS(integ.integrateWorld(p, 1, 3, Vector3d(std::nan(""), 0, 0)),
                    csqmi::InvalidArgument);
    CHECK_THROWS_AS(integ.integrateWorld(p, 1, 2, Vector3d::Zero()), csqmi::InvalidArgument);
  }
}

TEST_CASE("a scan spanning a huge box takes the sparse scratch path with the same result") {
  for (bool discretize : {false, true}) {
    auto& g = csqmi::test::rng();
    OccupancyMap map(MapConfig{0.1, {}});
    IntegratorConfig cfg;
    cfg.max_range_m = -1.0;       // unlimited
    cfg.discretize = discretize;  // discretize: the points' box is too big for the stamp grid too
    ScanIntegrator integ(map, cfg);
    Reference ref{0.1};
    // Points 400 m apart: the bounding box is far beyond the dense scratch limit.
    std::vector<Vector3f> pts = randomScan(g, 200, 2.0);
    pts.emplace_back(200.0f, 0.0f, 0.0f);
    pts.emplace_back(-150.0f, 180.0f, 40.0f);
    for (int scan = 0; scan < 3; ++scan) {
      const auto T =
          csqmi::makePose(Vector3d(0.0, 0.1 * scan, 0.0), Eigen::Quaterniond::Identity());
      integ.integrate(pts, T);
      ref.insert(pts, T, -1.0, 0.0, discretize);
      INFO("discretize " << discretize << " scan " << scan);
      requireSame(map, ref);
    }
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
  IntegratorConfig unlimited;
  unlimited.max_range_m = -1.0;  // a limited range would shorten the far point and accept it
  ScanIntegrator integ(map, unlimited);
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

TEST_CASE("the defaults are the CLI's: 4.5 m range and every thread") {
  const IntegratorConfig cfg;
  CHECK(cfg.max_range_m == 4.5);  // the paper's RGB-D z_max (seed Sect. VI), csqmi map's default
  CHECK(cfg.num_threads == 0);    // 0 = all OpenMP threads
  CHECK_FALSE(cfg.discretize);
  CHECK(cfg.min_range_m == 0.0);
  // Hand-worked: from the centre of cell 0, a point 6 m along +x clears cells 0..44 (up to
  // 4.5 m = the border of cell 45) and marks no hit.
  OccupancyMap map;
  ScanIntegrator integ(map, cfg);
  const auto T = csqmi::makePose(Vector3d(0.05, 0.05, 0.05), Eigen::Quaterniond::Identity());
  const ScanStats st = integ.integrate(std::vector<Vector3f>{{6.0f, 0.0f, 0.0f}}, T);
  CHECK(st.truncated_max_range == 1);
  CHECK(map.state(VoxelKey(44, 0, 0)) == CellState::kFree);
  CHECK(map.state(VoxelKey(45, 0, 0)) == CellState::kUnknown);
  CHECK(map.state(VoxelKey(60, 0, 0)) == CellState::kUnknown);
  CHECK(map.countCells().free == 45);
}

namespace {
// A scan large enough for several threads, with what real clouds hold: NaN holes, points nearer
// than min range, points beyond max range and runs of neighbours that share a cell.
std::vector<Vector3f> bigMixedScan(std::mt19937_64& g, int n) {
  std::vector<Vector3f> pts = randomScan(g, n, 4.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < pts.size(); ++i) {
    if (i % 97 == 5) pts[i] = Vector3f(nan, nan, nan);
    if (i % 89 == 7) pts[i] *= 0.05f;                        // below min range
    if (i % 13 == 1 && i > 0) pts[i] = pts[i - 1];           // a neighbour in the same cell
    if (i % 211 == 3) pts[i] = Vector3f(9.0f, 1.0f, -2.0f);  // beyond max range
  }
  return pts;
}
}  // namespace

TEST_CASE("one and two threads give the reference's map, default and discretize") {
  for (bool discretize : {false, true}) {
    auto& g = csqmi::test::rng();
    std::vector<std::vector<Vector3f>> scans;
    std::vector<csqmi::Pose> poses;
    Reference ref{0.1};
    for (int scan = 0; scan < 3; ++scan) {
      scans.push_back(bigMixedScan(g, 30000));  // above the 20,000-point single-thread cut-off
      poses.push_back(
          csqmi::makePose(Vector3d(0.07 * scan, -0.03 * scan, 0.02),
                          Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * scan, Vector3d::UnitZ()))));
    }
    for (unsigned threads : {1u, 2u}) {
      OccupancyMap map(MapConfig{0.1, {}});
      IntegratorConfig cfg;
      cfg.discretize = discretize;
      cfg.max_range_m = 3.5;
      cfg.min_range_m = 0.3;
      cfg.num_threads = threads;
      ScanIntegrator integ(map, cfg);
      ScanStats total;
      size_t nonfinite = 0;
      for (size_t scan = 0; scan < scans.size(); ++scan) {
        total += integ.integrate(scans[scan], poses[scan]);
        for (const Vector3f& p : scans[scan]) nonfinite += p.allFinite() ? 0 : 1;
      }
      if (threads == 1) {
        for (size_t scan = 0; scan < scans.size(); ++scan) {
          ref.insert(scans[scan], poses[scan], 3.5, 0.3, discretize);
        }
      }
      INFO("discretize " << discretize << " threads " << threads);
      requireSame(map, ref);
      CHECK(nonfinite > 500);
      CHECK(total.dropped_nonfinite == nonfinite);
      CHECK(total.points_in == 3 * 30000);
    }
  }
}

TEST_CASE("discretize de-duplicates correctly over 300 scans (past the 8-bit stamp wrap)") {
  auto& g = csqmi::test::rng();
  OccupancyMap map(MapConfig{0.1, {}});
  IntegratorConfig cfg;
  cfg.discretize = true;
  cfg.max_range_m = 2.0;
  ScanIntegrator integ(map, cfg);
  Reference ref{0.1};
  // Few points, all in a small box, from an origin that wanders a little: cells are revisited
  // in almost every scan, including scans exactly 255 and 256 apart.
  for (int scan = 0; scan < 300; ++scan) {
    const auto T = csqmi::makePose(Vector3d(0.01 * (scan % 7), 0.02 * (scan % 5), 0.0),
                                   Eigen::Quaterniond::Identity());
    std::vector<Vector3f> pts = randomScan(g, 60, 1.2);
    for (int i = 0; i < 20; ++i) pts.push_back(pts[static_cast<size_t>(i)]);  // duplicates
    integ.integrate(pts, T);
    ref.insert(pts, T, 2.0, 0.0, true);
    if (scan % 25 == 0 || scan >= 250) {
      INFO("scan " << scan);
      requireSame(map, ref);
    }
  }
  requireSame(map, ref);
}

TEST_CASE("with two threads the first bad point in input order is reported, map unchanged") {
  for (bool discretize : {false, true}) {
    auto& g = csqmi::test::rng();
    std::vector<Vector3f> pts = randomScan(g, 50000, 3.0);
    pts[30001] = Vector3f(2e6f, 0.0f, 0.0f);  // 2,000 km: outside the +-104 km key range
    pts[41234] = Vector3f(0.0f, -3e6f, 0.0f);
    OccupancyMap map;
    IntegratorConfig cfg;
    cfg.max_range_m = -1.0;  // unlimited: far points are not shortened, so they are rejected
    cfg.discretize = discretize;
    cfg.num_threads = 2;
    ScanIntegrator integ(map, cfg);
    INFO("discretize " << discretize);
    CHECK_THROWS_WITH(integ.integrate(pts, csqmi::Pose::Identity()),
                      Catch::Contains("point 30001 ") && Catch::Contains("outside"));
    CHECK(map.numKnown() == 0);
    // The same integrator then works normally.
    pts[30001] = pts[41234] = Vector3f(1.0f, 0.0f, 0.0f);
    CHECK(integ.integrate(pts, csqmi::Pose::Identity()).points_used > 0);
    CHECK(map.state(VoxelKey(10, 0, 0)) == CellState::kOccupied);
  }
}

TEST_CASE("discretize's keys are those of Eigen's R * p + t, pairs and single points alike") {
  // With unlimited range every distinct endpoint cell is hit and hits win, so the occupied cells
  // are exactly the distinct keys of the transformed points, computed here with the scalar
  // Eigen expression (the arithmetic the vectorised key pass must reproduce bit for bit).
  auto& g = csqmi::test::rng();
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(csqmi::test::uniform(g, -3, 3),
                          Vector3d(csqmi::test::uniform(g, -1, 1), csqmi::test::uniform(g, -1, 1),
                                   csqmi::test::uniform(g, -1, 1))
                              .normalized())
            .matrix();
    const Vector3d t(csqmi::test::uniform(g, -2, 2), csqmi::test::uniform(g, -2, 2),
                     csqmi::test::uniform(g, -2, 2));
    csqmi::Pose T = csqmi::Pose::Identity();
    T.linear() = R;
    T.translation() = t;
    std::vector<Vector3f> pts = randomScan(g, 25001 + trial, 3.0);  // odd counts: a lone last point
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (size_t i = 3; i < pts.size(); i += 101 + trial) pts[i].y() = nan;  // breaks some pairs
    std::set<VoxelKey> expected;
    for (const Vector3f& s : pts) {
      if (!s.allFinite()) continue;
      VoxelKey k;
      REQUIRE(coordToKeyChecked(R * Vector3d(s.x(), s.y(), s.z()) + t, 1.0 / 0.1, &k));
      expected.insert(k);
    }
    for (unsigned threads : {1u, 2u}) {
      OccupancyMap map(MapConfig{0.1, {}});
      IntegratorConfig cfg;
      cfg.discretize = true;
      cfg.max_range_m = -1.0;
      cfg.num_threads = threads;
      ScanIntegrator integ(map, cfg);
      const ScanStats st = integ.integrate(pts, T);
      INFO("trial " << trial << " threads " << threads);
      CHECK(st.points_used == expected.size());
      std::set<VoxelKey> occupied;
      map.forEachOccupied([&](const VoxelKey& k, float) { occupied.insert(k); });
      CHECK(occupied == expected);
    }
  }
}
