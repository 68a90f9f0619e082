// The Amanatides-Woo traversals against a brute-force oracle: for every cell in the segment's
// bounding box, intersect the segment with the cell (slab test) and collect the cells it passes
// through with positive length.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <set>
#include <vector>

#include "csqmi/mapping/ray_traversal.hpp"
#include "test_support.hpp"

using namespace csqmi::mapping;
using Eigen::Vector3d;

namespace {

struct Interval {
  double t0, t1;
};

/// Parameter interval (in metres along the unit direction, or segment parameter) where the ray
/// origin + t * dir lies in the closed cell. Empty when t0 > t1.
Interval slab(const Vector3d& o, const Vector3d& d, const VoxelKey& k, double res) {
  double t0 = -1e300, t1 = 1e300;
  for (int a = 0; a < 3; ++a) {
    const double lo = k[a] * res, hi = (k[a] + 1) * res;
    if (d[a] == 0.0) {
      // Half-open cells [lo, hi): a ray running along a face belongs to the upper cell.
      if (o[a] < lo || o[a] >= hi) return {1, 0};
      continue;
    }
    double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return {t0, t1};
}

VoxelKey keyOfPoint(const Vector3d& p, double res) {
  VoxelKey k;
  REQUIRE(coordToKeyChecked(p, 1.0 / res, &k));
  return k;
}

/// Cells the segment o -> e crosses with length > eps (segment parameter in [0, 1]).
std::set<VoxelKey> bruteForceSegment(const Vector3d& o, const Vector3d& e, double res, double eps) {
  const VoxelKey ko = keyOfPoint(o, res), ke = keyOfPoint(e, res);
  std::set<VoxelKey> out;
  const Vector3d d = e - o;
  for (int z = std::min(ko.z, ke.z); z <= std::max(ko.z, ke.z); ++z)
    for (int y = std::min(ko.y, ke.y); y <= std::max(ko.y, ke.y); ++y)
      for (int x = std::min(ko.x, ke.x); x <= std::max(ko.x, ke.x); ++x) {
        const Interval iv = slab(o, d, VoxelKey(x, y, z), res);
        const double a = std::max(iv.t0, 0.0), b = std::min(iv.t1, 1.0);
        if (b - a > eps) out.insert(VoxelKey(x, y, z));
      }
  return out;
}

void checkSegment(const Vector3d& o, const Vector3d& e, double res) {
  const VoxelKey ko = keyOfPoint(o, res), ke = keyOfPoint(e, res);
  std::vector<VoxelKey> visited;
  forEachSegmentKey(o, e, ko, ke, res, [&](const VoxelKey& k) { visited.push_back(k); });
  const int64_t manhattan = std::abs(ke.x - ko.x) + std::abs(ke.y - ko.y) + std::abs(ke.z - ko.z);
  INFO("origin " << o.transpose() << " end " << e.transpose());
  if (ko == ke) {
    REQUIRE(visited.empty());
    return;
  }
  REQUIRE(static_cast<int64_t>(visited.size()) == manhattan);
  REQUIRE(visited.front() == ko);
  // 6-connected path that ends next to the end cell.
  for (size_t i = 1; i <= visited.size(); ++i) {
    const VoxelKey& a = visited[i - 1];
    const VoxelKey& b = i < visited.size() ? visited[i] : ke;
    REQUIRE(std::abs(a.x - b.x) + std::abs(a.y - b.y) + std::abs(a.z - b.z) == 1);
  }
  // Every cell crossed with positive length is visited (or is the end cell) ...
  std::set<VoxelKey> got(visited.begin(), visited.end());
  got.insert(ke);
  for (const VoxelKey& k : bruteForceSegment(o, e, res, 1e-9)) {
    REQUIRE(got.count(k) == 1);
  }
  // ... and every visited cell at least touches the segment.
  const Vector3d d = e - o;
  for (const VoxelKey& k : visited) {
    const Interval iv = slab(o, d, k, res);
    REQUIRE(std::min(iv.t1, 1.0) - std::max(iv.t0, 0.0) >= -1e-9);
  }
}

}  // namespace

TEST_CASE("segment traversal matches brute force on thousands of random rays") {
  auto& g = csqmi::test::rng();
  for (double res : {0.1, 0.05, 0.37}) {
    for (int i = 0; i < 3000; ++i) {
      const Vector3d o(csqmi::test::uniform(g, -3, 3), csqmi::test::uniform(g, -3, 3),
                       csqmi::test::uniform(g, -3, 3));
      const Vector3d e =
          o + Vector3d(csqmi::test::uniform(g, -4, 4), csqmi::test::uniform(g, -4, 4),
                       csqmi::test::uniform(g, -4, 4));
      checkSegment(o, e, res);
    }
  }
}

TEST_CASE("segment traversal on axis-aligned rays and rays through edges and corners") {
  auto& g = csqmi::test::rng();
  const double res = 0.5;  // exact in binary, so grid lines are hit exactly
  for (int i = 0; i < 2000; ++i) {
    // Origin and end on grid points or half-grid points; many rays run along faces and edges
    // or pass exactly through corners.
    auto gridCoord = [&]() { return std::round(csqmi::test::uniform(g, -8, 8)) * 0.25; };
    Vector3d o(gridCoord(), gridCoord(), gridCoord());
    Vector3d e(gridCoord(), gridCoord(), gridCoord());
    const int mode = i % 4;
    if (mode == 0) e = o + Vector3d(gridCoord() * 4, 0, 0);                        // axis-aligned x
    if (mode == 1) e = o + Vector3d(0, 0, gridCoord() * 4);                        // axis-aligned z
    if (mode == 2) e = o + Vector3d(1, 1, 1) * std::round(gridCoord() * 8) * 0.5;  // diagonals
    checkSegment(o, e, res);
  }
}

TEST_CASE("beam traversal yields ordered cells with exact entry and exit distances") {
  auto& g = csqmi::test::rng();
  const double res = 0.1;
  for (int i = 0; i < 2000; ++i) {
    const Vector3d o(csqmi::test::uniform(g, -2, 2), csqmi::test::uniform(g, -2, 2),
                     csqmi::test::uniform(g, -2, 2));
    Vector3d d(csqmi::test::uniform(g, -1, 1), csqmi::test::uniform(g, -1, 1),
               csqmi::test::uniform(g, -1, 1));
    if (i % 10 == 0) d = Vector3d(1, 0, 0);  // axis-aligned
    if (i % 10 == 1) d = Vector3d(0, -1, 1);
    d.normalize();
    const double range = csqmi::test::uniform(g, 0.05, 4.5);
    std::vector<VoxelKey> keys;
    std::vector<std::pair<double, double>> ts;
    forEachBeamCell(o, d, range, res, [&](const VoxelKey& k, double t0, double t1) {
      keys.push_back(k);
      ts.emplace_back(t0, t1);
    });
    INFO("origin " << o.transpose() << " dir " << d.transpose() << " range " << range);
    REQUIRE(!keys.empty());
    REQUIRE(ts.front().first == 0.0);
    REQUIRE(ts.back().second == Approx(range).margin(1e-12));
    for (size_t j = 0; j < keys.size(); ++j) {
      const Interval iv = slab(o, d, keys[j], res);
      // Entry and exit agree with the slab intersection of the cell (clipped to [0, range]).
      REQUIRE(ts[j].first == Approx(std::max(iv.t0, 0.0)).margin(1e-9));
      REQUIRE(ts[j].second == Approx(std::min(iv.t1, range)).margin(1e-9));
      if (j > 0) REQUIRE(ts[j].first == Approx(ts[j - 1].second).margin(1e-12));
    }
    // Brute force: every cell the ray crosses with positive length within range is listed.
    const Vector3d e = o + d * range;
    std::set<VoxelKey> got(keys.begin(), keys.end());
    for (const VoxelKey& k : bruteForceSegment(o, e, res, 1e-9)) REQUIRE(got.count(k) == 1);
  }
}

TEST_CASE("beam traversal stops when the visitor says so") {
  int n = 0;
  const int64_t visited = forEachBeamCell(Vector3d(0.05, 0.05, 0.05), Vector3d(1, 0, 0), 10.0, 0.1,
                                          [&](const VoxelKey&, double, double) { return ++n < 5; });
  CHECK(n == 5);
  CHECK(visited == 5);
  // 10 m at 0.1 m from a cell centre along +x: 100 cells plus the partial first/last cell.
  int64_t all = forEachBeamCell(Vector3d(0.05, 0.05, 0.05), Vector3d(1, 0, 0), 10.0, 0.1,
                                [](const VoxelKey&, double, double) {});
  CHECK(all == 101);
}
