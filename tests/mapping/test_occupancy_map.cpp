#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <thread>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "test_support.hpp"

using namespace csqmi::mapping;

TEST_CASE("log-odds update follows eq. (1)-(2) with OctoMap's clamping") {
  OccupancyMap map;
  const VoxelKey k(3, -4, 5);
  CHECK(map.state(k) == CellState::kUnknown);
  CHECK(map.probability(k) == 0.5);
  map.integrateHit(k);
  // eq. (1) by hand: prior 0.5, one hit with p = 0.7 gives 0.7.
  CHECK(map.probability(k) == Approx(0.7).epsilon(1e-6));
  map.integrateHit(k);
  // Two hits: odds (0.7/0.3)^2 -> p = 0.49 / (0.49 + 0.09).
  CHECK(map.probability(k) == Approx(0.49 / 0.58).epsilon(1e-6));
  for (int i = 0; i < 20; ++i) map.integrateHit(k);
  CHECK(map.probability(k) == Approx(0.971).epsilon(1e-6));  // clamp_max
  for (int i = 0; i < 40; ++i) map.integrateMiss(k);
  CHECK(map.probability(k) == Approx(0.1192).epsilon(1e-5));  // clamp_min
  CHECK(map.state(k) == CellState::kFree);
  map.integrateHit(k);
  map.integrateHit(k);
  map.integrateHit(k);
  CHECK(map.state(k) == CellState::kOccupied);
}

TEST_CASE("sparse map agrees with a std::map reference under random updates") {
  auto& g = csqmi::test::rng();
  OccupancyMap map;
  std::map<VoxelKey, float> ref;
  const LogOddsParams lo(OccupancyParams{});
  for (int i = 0; i < 200000; ++i) {
    const VoxelKey k(static_cast<int32_t>(csqmi::test::uniform(g, -40, 40)),
                     static_cast<int32_t>(csqmi::test::uniform(g, -40, 40)),
                     static_cast<int32_t>(csqmi::test::uniform(g, -5, 5)));
    const bool hit = csqmi::test::uniform(g, 0, 1) < 0.3;
    map.updateLogOdds(k, hit ? lo.hit : lo.miss);
    float& r = ref.emplace(k, 0.0f).first->second;
    r = std::min(std::max(r + (hit ? lo.hit : lo.miss), lo.min), lo.max);
  }
  REQUIRE(map.numKnown() == ref.size());
  size_t occ = 0;
  for (const auto& [k, v] : ref) {
    REQUIRE(map.logOdds(k).has_value());
    REQUIRE(*map.logOdds(k) == v);
    occ += v > 0.0f ? 1 : 0;
  }
  const CellCounts c = map.countCells();
  CHECK(c.occupied == occ);
  CHECK(c.known() == ref.size());
  // Iteration visits each known cell exactly once with its value.
  size_t n = 0;
  map.forEachKnown([&](const VoxelKey& k, float v) {
    ++n;
    REQUIRE(ref.at(k) == v);
  });
  CHECK(n == ref.size());
  size_t nocc = 0;
  map.forEachOccupied([&](const VoxelKey& k, float) {
    ++nocc;
    REQUIRE(ref.at(k) > 0.0f);
  });
  CHECK(nocc == occ);
  // Unknown cells stay unknown.
  CHECK_FALSE(map.isKnown(VoxelKey(100, 100, 100)));
  // Copies are deep.
  OccupancyMap copy = map;
  map.clear();
  CHECK(map.numKnown() == 0);
  CHECK(copy.numKnown() == ref.size());
  CHECK(*copy.logOdds(ref.begin()->first) == ref.begin()->second);
}

TEST_CASE("accessors see the same values as the map, across block borders") {
  OccupancyMap map;
  for (int x = -20; x < 20; ++x) map.setLogOdds(VoxelKey(x, x / 3, -x), static_cast<float>(x));
  OccupancyMap::ConstAccessor acc(map);
  for (int x = -20; x < 20; ++x) {
    const float* v = acc.findLogOdds(VoxelKey(x, x / 3, -x));
    REQUIRE(v != nullptr);
    REQUIRE(*v == static_cast<float>(x));
    REQUIRE(acc.findLogOdds(VoxelKey(x, x / 3 + 1, -x)) == nullptr);
  }
  OccupancyMap::Accessor wacc(map);
  for (int x = -20; x < 20; ++x) wacc.updateLogOdds(VoxelKey(x, 0, 0), 0.25f);
  CHECK(*map.logOdds(VoxelKey(-7, 0, 0)) == 0.25f);
  map.eraseCell(VoxelKey(-7, 0, 0));
  CHECK_FALSE(map.isKnown(VoxelKey(-7, 0, 0)));
  CHECK_THROWS_AS(map.setLogOdds(VoxelKey(0, 0, 0), NAN), csqmi::InvalidArgument);
}

TEST_CASE("castBeam reports occupancy along the ray, castRay finds the first occupied cell") {
  OccupancyMap map;
  // A wall of occupied cells at x index 12 (x in [1.2, 1.3)), free cells before it.
  for (int x = 0; x < 12; ++x) map.setLogOdds(VoxelKey(x, 0, 0), -2.0f);
  map.setLogOdds(VoxelKey(12, 0, 0), 3.0f);
  std::vector<BeamCell> cells;
  map.castBeam(Eigen::Vector3d(0.05, 0.05, 0.05), Eigen::Vector3d(1, 0, 0), 2.0,
               [&](const BeamCell& c) { cells.push_back(c); });
  REQUIRE(cells.size() == 21);
  CHECK(cells[0].probability == Approx(1.0 / (1.0 + std::exp(2.0))));
  CHECK(cells[12].probability == Approx(1.0 / (1.0 + std::exp(-3.0))));
  CHECK(cells[12].t_enter_m == Approx(1.15));
  CHECK(cells[13].probability == 0.5);  // unknown
  VoxelKey hit;
  auto d = map.castRay(Eigen::Vector3d(0.05, 0.05, 0.05), Eigen::Vector3d(1, 0, 0), 2.0, &hit);
  REQUIRE(d.has_value());
  CHECK(*d == Approx(1.15));
  CHECK(hit == VoxelKey(12, 0, 0));
  CHECK_FALSE(map.castRay(Eigen::Vector3d(0.05, 0.05, 0.05), Eigen::Vector3d(1, 0, 0), 1.0));
}

TEST_CASE("readers of a snapshot see its values while a writer thread rewrites the map") {
  // Oracle: std::map references of the values, the snapshot's (frozen) and the writer's.
  OccupancyMap map;
  std::map<VoxelKey, float> frozen;
  for (int i = 0; i < 100000; ++i) {
    const VoxelKey k(i % 97, i % 89, i % 13);
    map.setLogOdds(k, i % 7 - 3.0f);
    frozen[k] = i % 7 - 3.0f;
  }
  const OccupancyMap snap = map.snapshot();
  std::atomic<bool> writer_done{false};
  std::map<VoxelKey, float> written = frozen;
  size_t writer_mismatches = 0;
  // The writer rewrites every stored cell (each shared block is cloned at its first write),
  // grows new blocks beyond the snapshot's, erases some cells, and checks its own map.
  std::thread writer([&] {
    OccupancyMap::Accessor acc(map);
    for (int round = 0; round < 3; ++round) {
      for (auto& [k, v] : written) {
        const LogOddsParams& lo = map.logOddsParams();
        v = std::clamp(v + 0.85f, lo.min, lo.max);  // eq. (2) with clamping
        acc.updateLogOdds(k, 0.85f);
      }
      for (int i = 0; i < 2000; ++i) {
        const VoxelKey k(200 + i % 50, round * 40 + i % 37, i % 11);
        map.setLogOdds(k, 1.5f);
        written[k] = 1.5f;
      }
      for (int i = 0; i < 500; ++i) {
        const VoxelKey k(i % 97, i % 89, i % 13);
        map.eraseCell(k);
        written.erase(k);
      }
    }
    for (const auto& [k, v] : written) {
      const float* got = map.findLogOdds(k);
      writer_mismatches += got == nullptr || *got != v;
    }
    writer_mismatches += map.numKnown() != written.size();
    writer_done = true;
  });
  std::vector<size_t> bad(3, 0), reads(3, 0);
  std::vector<std::thread> readers;
  for (int t = 0; t < 3; ++t) {
    readers.emplace_back([&, t] {
      OccupancyMap::ConstAccessor acc(snap);
      // Keep reading until the writer is done (at least two full passes).
      for (int pass = 0; pass < 2 || !writer_done; ++pass) {
        for (int32_t x = 0; x < 97; x += 1 + t)
          for (int32_t y = 0; y < 89; y += 3)
            for (int32_t z = 0; z < 13; ++z) {
              const VoxelKey k(x, y, z);
              const auto it = frozen.find(k);
              const double want =
                  it == frozen.end() ? 0.5 : 1.0 / (1.0 + std::exp(-double{it->second}));
              bad[t] += !(std::fabs(snap.probability(k) - want) <= 1e-6);
              bad[t] += !(std::fabs(acc.probability(k) - want) <= 1e-6);
              ++reads[t];
            }
        bad[t] += snap.findLogOdds(VoxelKey(210, 0, 0)) != nullptr;  // the writer's new block
      }
    });
  }
  writer.join();
  for (auto& th : readers) th.join();
  CHECK(writer_mismatches == 0);
  for (int t = 0; t < 3; ++t) {
    CHECK(reads[t] > 0);
    CHECK(bad[t] == 0);
  }
  CHECK(snap.numKnown() == frozen.size());
}

TEST_CASE("memory accounting grows with blocks") {
  OccupancyMap map;
  const size_t empty = map.memoryBytes();
  map.setLogOdds(VoxelKey(0, 0, 0), 1.0f);
  CHECK(map.numBlocks() == 1);
  CHECK(map.memoryBytes() >= empty + sizeof(Block));
  for (int i = 0; i < 100; ++i) map.setLogOdds(VoxelKey(i * 8, 0, 0), 1.0f);
  CHECK(map.numBlocks() == 100);
  CHECK(map.memoryBytes() >= 100 * sizeof(Block));
}
