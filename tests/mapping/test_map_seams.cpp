// The map seams planners rely on: change tracking (version, changed blocks, the state-change log),
// box iteration, neighbours, copy-on-write snapshots read by other threads while a writer
// integrates, accessor epochs, and queries with keys outside the key range. Every check compares
// with a brute-force oracle (deep copies compared cell by cell, loops over every key).
#include <atomic>
#include <catch2/catch.hpp>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/scan_integrator.hpp"
#include "synthetic_room.hpp"
#include "test_support.hpp"

using namespace csqmi::mapping;

namespace {

// Every cell's state in a map, for comparisons.
std::map<VoxelKey, CellState> states(const OccupancyMap& m) {
  std::map<VoxelKey, CellState> out;
  m.forEachKnown([&](const VoxelKey& k, float v) { out[k] = m.stateOfLogOdds(v); });
  return out;
}

std::map<VoxelKey, float> values(const OccupancyMap& m) {
  std::map<VoxelKey, float> out;
  m.forEachKnown([&](const VoxelKey& k, float v) { out[k] = v; });
  return out;
}

// Cells whose state differs between two maps (either side unknown counts).
std::set<VoxelKey> stateDiff(const OccupancyMap& a, const OccupancyMap& b) {
  std::set<VoxelKey> out;
  const auto sa = states(a), sb = states(b);
  for (const auto& [k, s] : sa) {
    auto it = sb.find(k);
    if (it == sb.end() || it->second != s) out.insert(k);
  }
  for (const auto& [k, s] : sb)
    if (!sa.count(k)) out.insert(k);
  return out;
}

VoxelKey randomKey(std::mt19937_64& g, int lo, int hi) {
  std::uniform_int_distribution<int> d(lo, hi);
  return VoxelKey(d(g), d(g), d(g));
}

}  // namespace

TEST_CASE("neighbours: the 6 face and 26 full neighbours by hand") {
  const VoxelKey k(2, -3, 7);
  const auto n6 = neighbors6(k);
  const std::set<VoxelKey> s6(n6.begin(), n6.end());
  CHECK(s6 ==
        std::set<VoxelKey>{{1, -3, 7}, {3, -3, 7}, {2, -4, 7}, {2, -2, 7}, {2, -3, 6}, {2, -3, 8}});
  const auto n26 = neighbors26(k);
  const std::set<VoxelKey> s26(n26.begin(), n26.end());
  CHECK(s26.size() == 26);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        CHECK(s26.count(VoxelKey(k.x + dx, k.y + dy, k.z + dz)) == (dx || dy || dz ? 1u : 0u));
}

TEST_CASE("keys outside the key range read as unknown and never alias another block") {
  OccupancyMap map;
  map.setLogOdds(VoxelKey(0, 0, 0), static_cast<float>(logOdds(0.7)));
  // 2^21 cells away: the packed block key would wrap onto block (0, 0, 0).
  for (const VoxelKey bad :
       {VoxelKey(1 << 21, 0, 0), VoxelKey(0, -(1 << 21), 0), VoxelKey(0, 0, kKeyLimit),
        VoxelKey(-kKeyLimit - 1, 0, 0), VoxelKey(INT32_MAX, INT32_MIN, 0)}) {
    CHECK_FALSE(isValidKey(bad));
    CHECK(map.findLogOdds(bad) == nullptr);
    CHECK(map.state(bad) == CellState::kUnknown);
    CHECK(map.probability(bad) == 0.5);
    OccupancyMap::ConstAccessor acc(map);
    CHECK(acc.findLogOdds(bad) == nullptr);
    CHECK_THROWS_AS(map.updateLogOdds(bad, 1.f), csqmi::OutOfRange);
    OccupancyMap::Accessor wacc(map);
    CHECK_THROWS_AS(wacc.updateLogOdds(bad, 1.f), csqmi::OutOfRange);
  }
  CHECK(map.probability(VoxelKey(0, 0, 0)) == Approx(0.7).epsilon(1e-6));
  // The boundary keys themselves are valid.
  CHECK(isValidKey(VoxelKey(-kKeyLimit, kKeyLimit - 1, 0)));
}

TEST_CASE("the version increases with every writer and changed blocks are reported") {
  auto& g = csqmi::test::rng(11);
  OccupancyMap map;
  uint64_t v = map.version();
  auto expectBump = [&] {
    CHECK(map.version() > v);
    v = map.version();
  };
  map.updateLogOdds({1, 2, 3}, 0.4f);
  expectBump();
  map.setLogOdds({9, 2, 3}, -1.f);
  expectBump();
  map.eraseCell({9, 2, 3});
  expectBump();
  OccupancyMap::Accessor acc(map);
  acc.updateLogOdds({1, 2, 3}, 0.4f);
  expectBump();
  acc.updateLogOdds({1, 2, 4}, 0.4f);  // same block, cached
  expectBump();
  ScanIntegrator integ(map, IntegratorConfig{});
  integ.integrate(std::vector<Eigen::Vector3f>{{1.f, 0.f, 0.f}}, csqmi::Pose::Identity());
  expectBump();
  map.clear();
  expectBump();

  // Changed blocks since a version equal the blocks whose contents differ from a copy taken then.
  for (int i = 0; i < 300; ++i) map.updateLogOdds(randomKey(g, -30, 30), 0.3f);
  for (int round = 0; round < 20; ++round) {
    const OccupancyMap before = map;
    const uint64_t since = map.version();
    for (int i = 0; i < 40; ++i) {
      const VoxelKey k = randomKey(g, -30, 30);
      switch (i % 4) {
        case 0:
          map.updateLogOdds(k, -0.4f);
          break;
        case 1:
          map.setLogOdds(k, 2.f);
          break;
        case 2:
          map.eraseCell(k);
          break;
        default:
          OccupancyMap::Accessor(map).updateLogOdds(k, 0.85f);
      }
    }
    std::set<uint64_t> reported;
    map.forEachBlockChangedSince(since,
                                 [&](BlockView b) { reported.insert(packBlockKey(b.key())); });
    std::set<uint64_t> differ;
    const auto va = values(before), vb = values(map);
    for (const auto& [k, x] : vb) {
      auto it = va.find(k);
      if (it == va.end() || it->second != x) differ.insert(packBlockKey(blockOf(k)));
    }
    for (const auto& [k, x] : va)
      if (!vb.count(k)) differ.insert(packBlockKey(blockOf(k)));
    for (uint64_t b : differ) CHECK(reported.count(b) == 1);
    // And nothing far beyond: only blocks actually written (40 writes at most 40 blocks).
    CHECK(reported.size() <= 40);
  }
}

TEST_CASE("the state-change log holds every cell whose state changed, and only those") {
  auto& g = csqmi::test::rng(12);
  OccupancyMap map;
  map.setChangeLogging(true);
  uint64_t cursor = map.changeLogEnd();
  ScanIntegrator integ(map, IntegratorConfig{4.5, 0.0, false, false, 1});
  const auto scans = csqmi::test::syntheticRoomSequence(6);
  for (int round = 0; round < 14; ++round) {
    const OccupancyMap before = map;
    // Op by op oracle: which cells changed state at some point during the round.
    std::set<VoxelKey> changed_any;
    if (round < 6) {
      // A 640 x 480 scan with 4.5 m range (most updates keep the state; walls flip).
      const auto& s = scans[static_cast<size_t>(round)];
      const OccupancyMap pre = map;
      integ.integrate(s.S_points, s.T_W_S);
      const auto d = stateDiff(pre, map);
      changed_any.insert(d.begin(), d.end());
    } else {
      for (int i = 0; i < 500; ++i) {
        const VoxelKey k = randomKey(g, -12, 12);
        const CellState s0 = map.state(k);
        switch (i % 5) {
          case 0:
          case 1:
            map.updateLogOdds(k, (i % 2) ? 0.85f : -0.41f);
            break;
          case 2:
            map.setLogOdds(k, csqmi::test::uniform(g, -2, 2) > 0 ? 1.f : -1.f);
            break;
          case 3:
            map.eraseCell(k);
            break;
          default:
            OccupancyMap::Accessor(map).updateLogOdds(k, 0.85f);
        }
        if (map.state(k) != s0) changed_any.insert(k);
      }
    }
    std::set<VoxelKey> logged;
    REQUIRE(map.changeLogCovers(cursor));
    map.forEachStateChangeSince(cursor, [&](const VoxelKey& k) { logged.insert(k); });
    cursor = map.changeLogEnd();
    // Complete: every cell whose state differs from the start of the round is logged.
    for (const VoxelKey& k : stateDiff(before, map)) CHECK(logged.count(k) == 1);
    // Exact: the log holds exactly the cells that changed state at some point.
    CHECK(logged == changed_any);
    map.trimChangeLog(cursor);
    CHECK(map.changeLogCovers(cursor));
    CHECK_FALSE(map.changeLogCovers(cursor + 1));  // beyond the newest entry
  }
  // clear() restarts the log: old cursors are no longer covered (the consumer must rebuild).
  map.clear();
  CHECK_FALSE(map.changeLogCovers(cursor));
  CHECK_THROWS_AS(map.forEachStateChangeSince(cursor, [](const VoxelKey&) {}),
                  csqmi::InvalidArgument);
  CHECK(map.changeLogCovers(map.changeLogEnd()));
  OccupancyMap off;
  CHECK_FALSE(off.changeLogCovers(off.changeLogEnd()));  // logging is opt-in
}

TEST_CASE("box iteration visits exactly the cells of the box, by state") {
  auto& g = csqmi::test::rng(13);
  OccupancyMap map;
  for (int i = 0; i < 3000; ++i) {
    map.setLogOdds(randomKey(g, -20, 20), csqmi::test::uniform(g, -2, 2) > 0.3 ? 1.5f : -1.5f);
  }
  for (int trial = 0; trial < 30; ++trial) {
    VoxelKey lo = randomKey(g, -25, 15), hi;
    for (int a = 0; a < 3; ++a) hi[a] = lo[a] + static_cast<int>(csqmi::test::uniform(g, 0, 14));
    std::map<VoxelKey, CellState> seen;
    size_t calls = 0;
    map.forEachCellInBox(lo, hi, [&](const VoxelKey& k, CellState s, float v) {
      ++calls;
      seen[k] = s;
      CHECK((s == CellState::kUnknown) == std::isnan(v));
    });
    size_t expected = 1;
    for (int a = 0; a < 3; ++a) expected *= static_cast<size_t>(hi[a] - lo[a] + 1);
    CHECK(calls == expected);
    CHECK(seen.size() == expected);
    for (int32_t z = lo.z; z <= hi.z; ++z)
      for (int32_t y = lo.y; y <= hi.y; ++y)
        for (int32_t x = lo.x; x <= hi.x; ++x) CHECK(seen.at({x, y, z}) == map.state({x, y, z}));
    for (CellState which : {CellState::kUnknown, CellState::kFree, CellState::kOccupied}) {
      size_t n = 0;
      bool ok = true;
      map.forEachInBox(which, lo, hi, [&](const VoxelKey& k, CellState s) {
        ++n;
        ok = ok && s == which && map.state(k) == which;
      });
      size_t want = 0;
      for (const auto& [k, s] : seen) want += s == which ? 1 : 0;
      CHECK(ok);
      CHECK(n == want);
    }
  }
}

TEST_CASE("snapshots do not change when the original is written, and vice versa") {
  auto& g = csqmi::test::rng(14);
  OccupancyMap map;
  for (int i = 0; i < 5000; ++i) map.updateLogOdds(randomKey(g, -30, 30), 0.6f);
  OccupancyMap snap = map.snapshot();
  const auto frozen = values(map);
  CHECK(values(snap) == frozen);
  CHECK(snap.version() == map.version());
  for (int i = 0; i < 5000; ++i) map.updateLogOdds(randomKey(g, -30, 30), -0.7f);
  ScanIntegrator integ(map, IntegratorConfig{4.5, 0.0, true, false, 1});
  const auto s = csqmi::test::syntheticRoomScan(3);
  integ.integrate(s.S_points, s.T_W_S);
  map.eraseCell(frozen.begin()->first);
  CHECK(values(snap) == frozen);
  CHECK(snap.numKnown() == frozen.size());
  // Writing to the snapshot clones as well: the original keeps its values.
  const auto now = values(map);
  snap.updateLogOdds(now.begin()->first, 3.f);
  snap.setLogOdds(randomKey(g, -30, 30), -3.f);
  CHECK(values(map) == now);
  // A snapshot of a snapshot, then the middle one destroyed.
  OccupancyMap snap2 = snap.snapshot();
  const auto v2 = values(snap2);
  { OccupancyMap gone = std::move(snap); }
  CHECK(values(snap2) == v2);
}

TEST_CASE("accessors never read freed blocks after clear, assignment, move or a clone") {
  OccupancyMap map;
  map.setLogOdds({1, 1, 1}, 2.f);
  OccupancyMap::ConstAccessor acc(map);
  REQUIRE(acc.findLogOdds({1, 1, 1}) != nullptr);
  map.clear();  // frees the block acc cached
  CHECK(acc.findLogOdds({1, 1, 1}) == nullptr);
  map.setLogOdds({1, 1, 1}, -2.f);
  CHECK(*acc.findLogOdds({1, 1, 1}) == -2.f);
  OccupancyMap other;
  other.setLogOdds({1, 1, 2}, 1.f);
  map = other;  // copy assignment replaces every block
  CHECK(acc.findLogOdds({1, 1, 1}) == nullptr);
  CHECK(*acc.findLogOdds({1, 1, 2}) == 1.f);
  OccupancyMap taken = std::move(map);  // map is now empty
  CHECK(acc.findLogOdds({1, 1, 2}) == nullptr);
  CHECK(*OccupancyMap::ConstAccessor(taken).findLogOdds({1, 1, 2}) == 1.f);
  // A copy-on-write clone: the block acc cached may be released when the snapshot goes away.
  OccupancyMap::ConstAccessor tacc(taken);
  CHECK(*tacc.findLogOdds({1, 1, 2}) == 1.f);
  {
    OccupancyMap snap = taken.snapshot();
    taken.setLogOdds({1, 1, 2}, 0.5f);  // clones; the old block lives in snap only
  }
  CHECK(*tacc.findLogOdds({1, 1, 2}) == 0.5f);  // (ASan reports a use-after-free otherwise)
  OccupancyMap::Accessor wacc(taken);
  wacc.updateLogOdds({1, 1, 2}, 0.5f);
  taken.clear();
  wacc.updateLogOdds({1, 1, 2}, 0.5f);  // must not write into the freed block
  CHECK(taken.numKnown() == 1);
  CHECK(*taken.findLogOdds({1, 1, 2}) == 0.5f);
}

TEST_CASE("readers on snapshots while a writer thread integrates real scans") {
  // The writer integrates the synthetic room sequence; after each scan it publishes a snapshot
  // together with a deep copy made at the same moment. Readers compare the snapshot with the copy
  // cell by cell and cast rays through it while the writer keeps writing the original. If
  // copy-on-write were broken, a snapshot would change under a reader (and differ from its copy);
  // ThreadSanitizer reports any unsynchronised access (run by hand with -fsanitize=thread, see
  // docs/planning.md; TSan in CI is the reliability issue's).
  OccupancyMap map;
  ScanIntegrator integ(map, IntegratorConfig{4.5, 0.0, true, false, 1});
  const auto scans = csqmi::test::syntheticRoomSequence(8);
  struct Published {
    std::shared_ptr<const OccupancyMap> snap, copy;
    int id = -1;
  };
  std::mutex mu;
  std::condition_variable cv;
  Published latest;
  bool done = false;
  std::atomic<int> mismatches{0}, checked{0};
  auto reader = [&] {
    int last = -1;
    while (true) {
      Published p;
      {
        std::unique_lock<std::mutex> lock(mu);
        cv.wait(lock, [&] { return done || latest.id != last; });
        if (latest.id == last && done) return;
        p = latest;
      }
      last = p.id;
      // Read the snapshot concurrently with the writer: values and rays.
      size_t n = 0;
      p.snap->forEachKnown([&](const VoxelKey& k, float v) {
        const float* c = p.copy->findLogOdds(k);
        if (c == nullptr || *c != v) ++mismatches;
        ++n;
      });
      if (n != p.copy->numKnown()) ++mismatches;
      for (int i = 0; i < 200; ++i) {
        const double a = i * 0.0314;
        const Eigen::Vector3d o(0.3, 0.05, 0.25), d(std::cos(a), std::sin(a), 0.0);
        if (p.snap->castRay(o, d, 4.5) != p.copy->castRay(o, d, 4.5)) ++mismatches;
      }
      ++checked;
    }
  };
  std::thread r1(reader), r2(reader);
  for (size_t i = 0; i < scans.size(); ++i) {
    integ.integrate(scans[i].S_points, scans[i].T_W_S);
    Published p;
    p.snap = std::make_shared<const OccupancyMap>(map.snapshot());
    p.copy = std::make_shared<const OccupancyMap>(map);
    p.id = static_cast<int>(i);
    {
      std::lock_guard<std::mutex> lock(mu);
      latest = std::move(p);
    }
    cv.notify_all();
    // Keep writing while the readers work: a second pass of the same scan.
    integ.integrate(scans[i].S_points, scans[i].T_W_S);
  }
  {
    std::lock_guard<std::mutex> lock(mu);
    done = true;
  }
  cv.notify_all();
  r1.join();
  r2.join();
  CHECK(mismatches.load() == 0);
  CHECK(checked.load() >= 2);
}
