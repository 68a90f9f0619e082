// Frontier cells and clusters (Charrow et al. 2015, Sect. V). Oracles, all independent of the
// tracker's code:
//  - the frontier set: a brute-force sweep over every cell of the known cells' bounding box
//    grown by one cell, testing the definition with OccupancyMap::state() (unknown, centre inside
//    the box by Eigen's AlignedBox::contains, a 6-neighbour known free);
//  - clusters: the definition's invariants (a partition of the brute-force set, every cell within
//    the radius of its seed), a quadratic greedy clustering written here, and for incremental
//    updates the keep / dissolve rule checked against brute-force set differences;
//  - hand-worked cases (a single free cell, a free half-space).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/scan_integrator.hpp"
#include "csqmi/planning/frontiers.hpp"
#include "test_support.hpp"

using namespace csqmi;
using namespace csqmi::mapping;
using namespace csqmi::planning;

namespace {

using KeySet = std::set<uint64_t>;  // packed keys

// ---- oracles ----

KeySet bruteForceFrontier(const OccupancyMap& map, const FrontierConfig& cfg) {
  KeySet out;
  VoxelKey lo, hi;
  if (!map.knownBounds(&lo, &hi)) return out;
  for (int32_t z = lo.z - 1; z <= hi.z + 1; ++z)
    for (int32_t y = lo.y - 1; y <= hi.y + 1; ++y)
      for (int32_t x = lo.x - 1; x <= hi.x + 1; ++x) {
        const VoxelKey k(x, y, z);
        if (!isValidKey(k) || map.state(k) != CellState::kUnknown) continue;
        if (!cfg.box.isEmpty() && !cfg.box.contains(keyToCenter(k, map.resolution()))) continue;
        bool free_nb = false;
        for (const VoxelKey& n :
             {VoxelKey(x - 1, y, z), VoxelKey(x + 1, y, z), VoxelKey(x, y - 1, z),
              VoxelKey(x, y + 1, z), VoxelKey(x, y, z - 1), VoxelKey(x, y, z + 1)})
          free_nb = free_nb || map.state(n) == CellState::kFree;
        if (free_nb) out.insert(packKey(k));
      }
  return out;
}

KeySet trackerSet(const FrontierTracker& t) {
  KeySet out;
  t.forEachFrontierCell([&](const VoxelKey& k) { out.insert(packKey(k)); });
  return out;
}

double centreDistance(const VoxelKey& a, const VoxelKey& b, double res) {
  return (keyToCenter(a, res) - keyToCenter(b, res)).norm();
}

bool within(const VoxelKey& a, const VoxelKey& b, double res, double r) {
  return centreDistance(a, b, res) <= r * (1.0 + 1e-7);
}

// Greedy clustering as the paper states it, quadratic: the smallest packed key left is the seed
// and takes every remaining cell within the radius.
std::vector<std::vector<uint64_t>> greedyOracle(const KeySet& cells, double res, double r) {
  std::vector<uint64_t> left(cells.begin(), cells.end());  // ascending
  std::vector<std::vector<uint64_t>> out;
  std::vector<bool> taken(left.size(), false);
  for (size_t i = 0; i < left.size(); ++i) {
    if (taken[i]) continue;
    std::vector<uint64_t> c{left[i]};
    taken[i] = true;
    for (size_t j = i + 1; j < left.size(); ++j)
      if (!taken[j] && within(unpackKey(left[i]), unpackKey(left[j]), res, r)) {
        taken[j] = true;
        c.push_back(left[j]);
      }
    out.push_back(c);
  }
  return out;
}

// Checks every cluster invariant against the brute-force frontier set `truth`.
void checkClusters(const FrontierTracker& t, const OccupancyMap& map, const KeySet& truth) {
  const double res = map.resolution();
  const FrontierConfig& cfg = t.config();
  std::map<uint64_t, uint64_t> owner;  // cell -> cluster id
  std::set<uint64_t> ids;
  for (const FrontierCluster& c : t.clusters()) {
    INFO("cluster " << c.id);
    REQUIRE(ids.insert(c.id).second);  // unique
    CHECK(c.id == *ids.rbegin());      // ascending
    REQUIRE(t.cluster(c.id) == &c);
    REQUIRE(!c.cells.empty());
    CHECK(std::find(c.cells.begin(), c.cells.end(), c.seed) != c.cells.end());
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), free_sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    size_t faces = 0;
    uint64_t prev = 0;
    for (const VoxelKey& k : c.cells) {
      const uint64_t p = packKey(k);
      CHECK(p >= prev);  // ascending packed key
      prev = p;
      CHECK(truth.count(p) == 1);            // a frontier cell
      CHECK(owner.emplace(p, c.id).second);  // in no other cluster
      CHECK(within(k, c.seed, res, cfg.cluster_radius_m));
      CHECK(t.clusterOf(k) == c.id);
      sum += keyToCenter(k, res);
      lo = lo.cwiseMin(keyToMinCorner(k, res));
      hi = hi.cwiseMax(keyToMinCorner(k, res) + Eigen::Vector3d::Constant(res));
      const VoxelKey nbs[6] = {{k.x - 1, k.y, k.z}, {k.x + 1, k.y, k.z}, {k.x, k.y - 1, k.z},
                               {k.x, k.y + 1, k.z}, {k.x, k.y, k.z - 1}, {k.x, k.y, k.z + 1}};
      for (const VoxelKey& n : nbs)
        if (map.state(n) == CellState::kFree) {
          ++faces;
          free_sum += (keyToCenter(n, res) - keyToCenter(k, res)) / res;
        }
    }
    const Eigen::Vector3d centroid = sum / static_cast<double>(c.cells.size());
    CHECK((c.centroid - centroid).norm() < 1e-9);
    CHECK((c.bounds.min() - lo).norm() < 1e-9);
    CHECK((c.bounds.max() - hi).norm() < 1e-9);
    CHECK(c.small == (c.cells.size() < cfg.min_cluster_cells));
    CHECK(c.free_faces == faces);
    const Eigen::Vector3d side =
        free_sum.norm() > 1e-6 ? Eigen::Vector3d(free_sum.normalized()) : Eigen::Vector3d::Zero();
    CHECK((c.free_side - side).norm() < 1e-9);
  }
  CHECK(owner.size() == truth.size());  // every frontier cell is in a cluster
}

// ---- map generators ----

MapConfig mapConfig(double res = 0.1) {
  MapConfig c;
  c.resolution_m = res;
  return c;
}

// Random log-odds on a cube of cells: free, occupied or left unknown.
void randomFill(OccupancyMap& map, std::mt19937_64& g, const VoxelKey& lo, int edge,
                double p_known) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int z = 0; z < edge; ++z)
    for (int y = 0; y < edge; ++y)
      for (int x = 0; x < edge; ++x)
        if (u(g) < p_known)
          map.setLogOdds(VoxelKey(lo.x + x, lo.y + y, lo.z + z),
                         static_cast<float>(u(g) < 0.75 ? -1.0 - u(g) : 1.0 + u(g)));
}

// Random edits: setLogOdds to random values (any state), eraseCell.
void randomEdits(OccupancyMap& map, std::mt19937_64& g, const VoxelKey& lo, int edge, int count) {
  std::uniform_int_distribution<int> d(0, edge - 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < count; ++i) {
    const VoxelKey k(lo.x + d(g), lo.y + d(g), lo.z + d(g));
    const double r = u(g);
    if (r < 0.3) {
      map.eraseCell(k);
    } else {
      map.setLogOdds(k, static_cast<float>(r < 0.8 ? -1.5 : 1.5));
    }
  }
}

// A box room with box obstacles; a low-resolution depth camera ray-cast against it.
struct Room {
  Eigen::AlignedBox3d walls{Eigen::Vector3d(-1.03, -1.47, -0.46),
                            Eigen::Vector3d(2.97, 1.53, 1.21)};
  std::vector<Eigen::AlignedBox3d> obstacles;
};

Room randomRoom(std::mt19937_64& g) {
  Room room;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d c(test::uniform(g, -0.5, 2.5), test::uniform(g, -1.0, 1.0),
                            test::uniform(g, -0.2, 0.9));
    const Eigen::Vector3d h(test::uniform(g, 0.1, 0.4), test::uniform(g, 0.1, 0.4),
                            test::uniform(g, 0.1, 0.4));
    room.obstacles.emplace_back(c - h, c + h);
  }
  return room;
}

// Ray parameter of the first hit (walls from inside, obstacles from outside).
double castRoom(const Room& room, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t = 1e9;
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 0) t = std::min(t, (room.walls.max()[a] - o[a]) / d[a]);
    if (d[a] < 0) t = std::min(t, (room.walls.min()[a] - o[a]) / d[a]);
  }
  for (const auto& b : room.obstacles) {
    double t0 = 0.0, t1 = t;
    bool hit = true;
    for (int a = 0; a < 3 && hit; ++a) {
      if (std::abs(d[a]) < 1e-12) {
        hit = o[a] >= b.min()[a] && o[a] <= b.max()[a];
        continue;
      }
      double ta = (b.min()[a] - o[a]) / d[a], tb = (b.max()[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      hit = t0 <= t1;
    }
    if (hit && t0 > 0.0) t = std::min(t, t0);
  }
  return t;
}

// One scan: a 24 x 18 camera with a 58 x 48 deg field of view at a random free pose.
void integrateRandomScan(OccupancyMap& map, ScanIntegrator& integ, const Room& room,
                         std::mt19937_64& g) {
  Eigen::Vector3d o;
  do {
    o = Eigen::Vector3d(test::uniform(g, -0.8, 2.7), test::uniform(g, -1.2, 1.3),
                        test::uniform(g, -0.2, 1.0));
  } while (std::any_of(room.obstacles.begin(), room.obstacles.end(),
                       [&](const Eigen::AlignedBox3d& b) { return b.contains(o); }));
  const double yaw = test::uniform(g, -3.14159, 3.14159);
  const double pitch = test::uniform(g, -0.4, 0.4);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                                .matrix();
  std::vector<Eigen::Vector3f> pts;
  const int W = 24, H = 18;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const double az = (u - (W - 1) / 2.0) / (W - 1) * 58.0 * M_PI / 180.0;
      const double el = (v - (H - 1) / 2.0) / (H - 1) * 48.0 * M_PI / 180.0;
      const Eigen::Vector3d d = R * Eigen::Vector3d(std::cos(el) * std::cos(az),
                                                    std::cos(el) * std::sin(az), std::sin(el));
      pts.push_back((castRoom(room, o, d) * d).cast<float>());
    }
  Pose T = Pose::Identity();
  T.translation() = o;
  (void)map;
  integ.integrate(pts, T);
}

// Update, then compare: incremental == brute force == a fresh tracker's rebuild.
FrontierUpdate updateAndCheck(FrontierTracker& t, const OccupancyMap& map, bool expect_rebuild) {
  const FrontierUpdate u = t.update(map);
  CHECK(u.rebuilt == expect_rebuild);
  if (!u.rebuilt) CHECK(u.cells_examined <= 7 * u.changes_read);  // no sweep of the map
  const KeySet truth = bruteForceFrontier(map, t.config());
  REQUIRE(trackerSet(t) == truth);
  CHECK(t.numFrontierCells() == truth.size());
  FrontierTracker fresh(t.config());
  fresh.rebuild(map);
  CHECK(trackerSet(fresh) == truth);
  return u;
}

struct ClusterRecord {
  VoxelKey seed;
  std::vector<VoxelKey> cells;
};

std::map<uint64_t, ClusterRecord> record(const FrontierTracker& t) {
  std::map<uint64_t, ClusterRecord> out;
  for (const auto& c : t.clusters()) out[c.id] = {c.seed, c.cells};
  return out;
}

// The keep / dissolve rule of an update from `before` to `after` (brute-force sets).
void checkClusterChanges(const FrontierTracker& t, const FrontierUpdate& u,
                         const std::map<uint64_t, ClusterRecord>& old, const KeySet& before,
                         const KeySet& after, double res) {
  std::vector<uint64_t> appeared;
  for (uint64_t p : after)
    if (!before.count(p)) appeared.push_back(p);
  const uint64_t max_old = old.empty() ? 0 : old.rbegin()->first;
  std::set<uint64_t> removed(u.clusters_removed.begin(), u.clusters_removed.end());
  for (const auto& [id, rec] : old) {
    bool lost = false, gained = false;
    for (const VoxelKey& k : rec.cells) lost = lost || !after.count(packKey(k));
    for (uint64_t p : appeared)
      gained = gained || within(unpackKey(p), rec.seed, res, t.config().cluster_radius_m);
    INFO("old cluster " << id << " lost " << lost << " gained " << gained);
    const FrontierCluster* c = t.cluster(id);
    if (lost || gained) {
      CHECK(c == nullptr);
      CHECK(removed.count(id) == 1);
    } else {
      REQUIRE(c != nullptr);
      CHECK(c->cells == rec.cells);
      CHECK(c->seed == rec.seed);
      CHECK(removed.count(id) == 0);
    }
  }
  // Added ids are exactly the new ones, all larger than every old id (never reused).
  std::set<uint64_t> now;
  for (const auto& c : t.clusters()) now.insert(c.id);
  std::set<uint64_t> added_expected;
  for (uint64_t id : now)
    if (!old.count(id)) added_expected.insert(id);
  CHECK(std::set<uint64_t>(u.clusters_added.begin(), u.clusters_added.end()) == added_expected);
  for (uint64_t id : u.clusters_added) CHECK(id > max_old);
  CHECK(std::is_sorted(u.clusters_added.begin(), u.clusters_added.end()));
  CHECK(std::is_sorted(u.clusters_removed.begin(), u.clusters_removed.end()));
}

FrontierConfig boxConfig(double res) {
  FrontierConfig c;
  // Faces exactly on cell centres (inclusive) on two axes, off-grid on the third.
  c.box = Eigen::AlignedBox3d(Eigen::Vector3d((-3 + 0.5) * res, (-2 + 0.5) * res, -0.37),
                              Eigen::Vector3d((12 + 0.5) * res, (9 + 0.5) * res, 0.83));
  return c;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
TEST_CASE("frontiers: config validation names the bad fields", "[frontiers]") {
  FrontierConfig c;
  CHECK_NOTHROW(c.validate());
  CHECK_FALSE(c.bounded());
  c.cluster_radius_m = 0.0;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("cluster_radius_m"));
  c.cluster_radius_m = std::nan("");
  CHECK_THROWS_AS(FrontierTracker(c), InvalidArgument);
  c = FrontierConfig{};
  c.box = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, -1, 1));
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("box"));
  c.box = Eigen::AlignedBox3d(Eigen::Vector3d(0, std::nan(""), 0), Eigen::Vector3d(1, 1, 1));
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("NaN"));
  c.box = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, -INFINITY), Eigen::Vector3d(1, 1, INFINITY));
  CHECK_NOTHROW(c.validate());  // unbounded in z only
  CHECK(c.bounded());
}

TEST_CASE("frontiers: a single free cell by hand", "[frontiers]") {
  OccupancyMap map(mapConfig(0.1));
  map.setChangeLogging(true);
  const VoxelKey k(3, -2, 5);
  map.setLogOdds(k, -1.0f);
  FrontierTracker t;
  const FrontierUpdate u = t.update(map);
  CHECK(u.rebuilt);
  REQUIRE(t.numFrontierCells() == 6);
  for (const VoxelKey& n : neighbors6(k)) CHECK(t.isFrontier(n));
  CHECK_FALSE(t.isFrontier(k));
  // Neighbours are at most 0.2 m apart: one cluster, seeded at the smallest packed key (-z).
  REQUIRE(t.clusters().size() == 1);
  const FrontierCluster& c = t.clusters().front();
  CHECK(c.seed == VoxelKey(3, -2, 4));
  CHECK(c.cells.size() == 6);
  CHECK(c.free_faces == 6);
  CHECK(c.free_side.norm() == 0.0);  // directions cancel
  CHECK_FALSE(c.small);              // 6 >= 5
  CHECK((c.centroid - keyToCenter(k, 0.1)).norm() < 1e-12);
  CHECK(freeNeighbors(map, c) == std::vector<VoxelKey>{k});
  CHECK(u.clusters_added == std::vector<uint64_t>{c.id});

  // With a box whose face passes exactly through the centre of the +x neighbour: inclusive.
  FrontierConfig boxed;
  boxed.min_cluster_cells = 7;
  const Eigen::Vector3d cx = keyToCenter(VoxelKey(4, -2, 5), 0.1);
  boxed.box = Eigen::AlignedBox3d(cx, cx + Eigen::Vector3d(1, 1, 1));
  FrontierTracker tb(boxed);
  tb.update(map);
  REQUIRE(tb.numFrontierCells() == 1);
  CHECK(tb.isFrontier(VoxelKey(4, -2, 5)));
  REQUIRE(tb.clusters().size() == 1);
  CHECK(tb.clusters()[0].small);
  CHECK(tb.clusters()[0].free_side.isApprox(Eigen::Vector3d(-1, 0, 0)));
}

TEST_CASE("frontiers: a free half-space gives a plane facing -x", "[frontiers]") {
  OccupancyMap map(mapConfig(0.1));
  map.setChangeLogging(true);
  for (int z = 0; z < 6; ++z)
    for (int y = 0; y < 10; ++y)
      for (int x = -5; x < 0; ++x) map.setLogOdds(VoxelKey(x, y, z), -2.0f);
  // Occupied cells above and below the slab; the box keeps x >= 0 and y, z within the slab: the
  // only frontier cells are the x = 0 face.
  for (int y = 0; y < 10; ++y)
    for (int x = -6; x < 1; ++x) {
      map.setLogOdds(VoxelKey(x, y, -1), 2.0f);
      map.setLogOdds(VoxelKey(x, y, 6), 2.0f);
    }
  FrontierConfig cfg;
  cfg.box = Eigen::AlignedBox3d(Eigen::Vector3d(-0.001, 0.0, 0.0), Eigen::Vector3d(5, 1, 0.6));
  FrontierTracker t(cfg);
  t.update(map);
  CHECK(t.numFrontierCells() == 60);  // x = 0, y 0..9, z 0..5
  for (const auto& c : t.clusters()) CHECK(c.free_side.isApprox(Eigen::Vector3d(-1, 0, 0)));
  checkClusters(t, map, bruteForceFrontier(map, cfg));
}

TEST_CASE("frontiers: random maps and random edits, incremental equals brute force",
          "[frontiers]") {
  auto& g = test::rng();
  for (int trial = 0; trial < 6; ++trial) {
    const bool boxed = trial % 2 == 1;
    const double res = trial < 4 ? 0.1 : 0.25;
    FrontierConfig cfg = boxed ? boxConfig(res) : FrontierConfig{};
    cfg.cluster_radius_m = trial < 2 ? 0.4 : 0.33;
    INFO("trial " << trial);
    OccupancyMap map(mapConfig(res));
    map.setChangeLogging(true);
    const VoxelKey lo(-6, -4, -3);
    const int edge = 18;
    randomFill(map, g, lo, edge, trial % 3 == 0 ? 0.15 : 0.5);
    FrontierTracker t(cfg);
    FrontierUpdate u = updateAndCheck(t, map, true);
    checkClusters(t, map, bruteForceFrontier(map, cfg));
    for (int step = 0; step < 12; ++step) {
      INFO("step " << step);
      const auto old = record(t);
      const KeySet before = trackerSet(t);
      randomEdits(map, g, lo, edge, 1 + static_cast<int>(g() % 40));
      u = updateAndCheck(t, map, false);
      const KeySet after = bruteForceFrontier(map, cfg);
      checkClusters(t, map, after);
      checkClusterChanges(t, u, old, before, after, res);
      map.trimChangeLog(t.consumedCursor());  // the caller trims what the tracker consumed
    }
  }
}

TEST_CASE("frontiers: scan sequences with edits, incremental equals brute force", "[frontiers]") {
  auto& g = test::rng();
  for (int trial = 0; trial < 4; ++trial) {
    INFO("trial " << trial);
    const bool boxed = trial % 2 == 1;
    const double res = 0.1;
    FrontierConfig cfg = boxed ? boxConfig(res) : FrontierConfig{};
    OccupancyMap map(mapConfig(res));
    map.setChangeLogging(true);
    IntegratorConfig ic;
    ic.max_range_m = 2.5;
    ic.discretize = trial >= 2;
    ScanIntegrator integ(map, ic);
    const Room room = randomRoom(g);
    FrontierTracker t(cfg);
    bool first = true;
    size_t kept_total = 0;
    for (int step = 0; step < 14; ++step) {
      INFO("step " << step);
      const auto old = record(t);
      const KeySet before = trackerSet(t);
      integrateRandomScan(map, integ, room, g);
      if (step % 3 == 2) randomEdits(map, g, VoxelKey(-5, -5, -3), 12, 30);
      const FrontierUpdate u = updateAndCheck(t, map, first);
      first = false;
      const KeySet after = bruteForceFrontier(map, cfg);
      checkClusters(t, map, after);
      checkClusterChanges(t, u, old, before, after, res);
      kept_total += old.size() - u.clusters_removed.size();
    }
    CHECK(kept_total > 0);  // the keep rule was exercised, not only dissolutions
  }
}

TEST_CASE("frontiers: from-scratch clusters equal the greedy definition", "[frontiers]") {
  auto& g = test::rng();
  for (int trial = 0; trial < 4; ++trial) {
    const double res = 0.1;
    FrontierConfig cfg;
    cfg.cluster_radius_m = trial == 0 ? 0.4 : (trial == 1 ? 0.25 : (trial == 2 ? 0.05 : 1.2));
    OccupancyMap map(mapConfig(res));
    randomFill(map, g, VoxelKey(-5, -5, -2), 14, 0.3);
    FrontierTracker t(cfg);
    t.rebuild(map);
    const KeySet truth = bruteForceFrontier(map, cfg);
    REQUIRE(trackerSet(t) == truth);
    const auto expect = greedyOracle(truth, res, cfg.cluster_radius_m);
    REQUIRE(t.clusters().size() == expect.size());
    // Ids are handed out in creation order: ascending id is the greedy order.
    std::vector<const FrontierCluster*> by_id;
    for (const auto& c : t.clusters()) by_id.push_back(&c);
    for (size_t i = 0; i < expect.size(); ++i) {
      std::vector<uint64_t> got;
      for (const VoxelKey& k : by_id[i]->cells) got.push_back(packKey(k));
      CHECK(got == expect[i]);
      CHECK(packKey(by_id[i]->seed) == expect[i].front());
    }
    checkClusters(t, map, truth);
  }
}

TEST_CASE("frontiers: fallback rebuilds after clear, trim, logging off, other maps",
          "[frontiers]") {
  auto& g = test::rng();
  OccupancyMap map(mapConfig(0.1));
  map.setChangeLogging(true);
  const VoxelKey lo(-4, -4, -4);
  randomFill(map, g, lo, 12, 0.3);
  FrontierConfig cfg;
  FrontierTracker t(cfg);
  updateAndCheck(t, map, true);

  SECTION("clear") {
    map.clear();
    updateAndCheck(t, map, true);
    CHECK(t.numFrontierCells() == 0);
    CHECK(t.clusters().empty());
    randomFill(map, g, lo, 12, 0.3);
    updateAndCheck(t, map, false);  // the log restarted at clear(): covered again
  }
  SECTION("a trimmed log") {
    randomEdits(map, g, lo, 12, 20);
    map.trimChangeLog(map.changeLogEnd());  // beyond the tracker's cursor
    CHECK_FALSE(map.changeLogCovers(t.consumedCursor()));
    updateAndCheck(t, map, true);
    randomEdits(map, g, lo, 12, 20);
    updateAndCheck(t, map, false);
  }
  SECTION("logging off and on again") {
    map.setChangeLogging(false);
    randomEdits(map, g, lo, 12, 20);
    updateAndCheck(t, map, true);  // not covered: rebuild, still exact
    map.setChangeLogging(true);
    randomEdits(map, g, lo, 12, 20);
    updateAndCheck(t, map, true);  // the log restarted after the tracker's cursor
    randomEdits(map, g, lo, 12, 20);
    updateAndCheck(t, map, false);
  }
  SECTION("a rebuild keeps the clusters the difference did not touch") {
    const auto old = record(t);
    const KeySet before = trackerSet(t);
    map.setChangeLogging(false);
    randomEdits(map, g, lo, 12, 5);
    const FrontierUpdate u = updateAndCheck(t, map, true);
    const KeySet after = bruteForceFrontier(map, cfg);
    checkClusters(t, map, after);
    checkClusterChanges(t, u, old, before, after, 0.1);
  }
  SECTION("another map object, and snapshots") {
    OccupancyMap copy(map);  // copies carry no log
    copy.setChangeLogging(true);
    randomEdits(copy, g, lo, 12, 20);
    updateAndCheck(t, copy, true);
    randomEdits(copy, g, lo, 12, 20);
    updateAndCheck(t, copy, false);
    // A planner thread tracking successive snapshots of a writer's map.
    FrontierTracker ts(cfg);
    OccupancyMap s1 = map.snapshot();
    CHECK(ts.updateFromSnapshot(s1).rebuilt);
    randomEdits(map, g, lo, 12, 20);
    OccupancyMap s2 = map.snapshot();
    const FrontierUpdate u = ts.updateFromSnapshot(s2);
    CHECK_FALSE(u.rebuilt);
    CHECK(trackerSet(ts) == bruteForceFrontier(map, cfg));
    checkClusters(ts, s2, bruteForceFrontier(s2, cfg));
    map.trimChangeLog(ts.consumedCursor());
    CHECK(t.update(s2).rebuilt);  // update() insists on the same object
  }
  SECTION("another resolution drops every cluster") {
    std::vector<uint64_t> ids;
    for (const auto& c : t.clusters()) ids.push_back(c.id);
    std::sort(ids.begin(), ids.end());
    OccupancyMap coarse(mapConfig(0.2));
    coarse.setChangeLogging(true);
    randomFill(coarse, g, lo, 8, 0.3);
    const FrontierUpdate u = updateAndCheck(t, coarse, true);
    CHECK(u.clusters_removed == ids);
    checkClusters(t, coarse, bruteForceFrontier(coarse, cfg));
  }
}

TEST_CASE("frontiers: the packed-key hash map against std::map", "[frontiers]") {
  // Few live keys on small tables, many trials: probe runs that wrap around the table's end occur
  // a few hundred times (the case backward-shift deletion gets wrong most easily).
  auto& g = test::rng();
  for (int trial = 0; trial < 200; ++trial) {
    planning::detail::PackedKeyMap m;
    m.reset(static_cast<size_t>(g() % 40));
    std::map<uint64_t, uint64_t> oracle;
    std::vector<uint64_t> keys(8 + g() % 200);
    for (uint64_t& k : keys) k = g() >> 2;  // packed keys are < 2^63
    for (int op = 0; op < 1000; ++op) {
      const uint64_t k = keys[g() % keys.size()];
      const uint64_t v = g();
      if (g() % 3 == 0) {
        REQUIRE(m.erase(k) == (oracle.erase(k) == 1));
      } else {
        REQUIRE(m.insert(k, v) == oracle.emplace(k, v).second);
      }
      if (op % 50 == 0 || op == 999) {
        REQUIRE(m.size() == oracle.size());
        for (uint64_t key : keys) {
          const uint64_t* f = m.find(key);
          auto it = oracle.find(key);
          REQUIRE((f != nullptr) == (it != oracle.end()));
          if (f) REQUIRE(*f == it->second);
        }
        size_t n = 0;
        m.forEach([&](uint64_t key, uint64_t val) {
          ++n;
          REQUIRE(oracle.at(key) == val);
        });
        REQUIRE(n == oracle.size());
      }
    }
  }
}
