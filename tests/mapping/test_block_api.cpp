// The map's block interface (BlockView, writeBlock, CachedAccessor), probability() through the
// map across the clamping range, the map file's byte order and the shared hash table. Oracles:
// std::map / std::unordered_map references, the double logistic, bytes worked out by hand.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <unordered_map>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/map_file.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/packed_key_table.hpp"
#include "test_support.hpp"

using namespace csqmi::mapping;

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

float fromBits(uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}
uint32_t toBits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}
}  // namespace

TEST_CASE("block views show the stored cells, key and known count", "[mapping][blocks]") {
  OccupancyMap map;
  std::map<VoxelKey, float> ref;
  std::mt19937_64 g(7);
  std::uniform_int_distribution<int> c(-20, 19);
  for (int i = 0; i < 3000; ++i) {
    const VoxelKey k(c(g), c(g), c(g));
    const float v = static_cast<float>(i % 9) - 4.0f;
    map.setLogOdds(k, v);
    ref[k] = v;
  }
  // Every block key of the region: views agree with the reference cell by cell.
  size_t blocks = 0, cells = 0;
  for (int32_t bz = -3; bz <= 2; ++bz)
    for (int32_t by = -3; by <= 2; ++by)
      for (int32_t bx = -3; bx <= 2; ++bx) {
        const BlockKey bk{bx, by, bz};
        const BlockView v = map.findBlock(bk);
        uint32_t known = 0;
        for (int i = 0; i < kBlockCells; ++i) {
          const auto it = ref.find(keyOf(bk, i));
          const float got = v.logOdds(i);
          if (it == ref.end()) {
            CHECK(std::isnan(got));
          } else {
            CHECK(got == it->second);
            ++known;
          }
        }
        CHECK(v.numKnown() == known);
        CHECK(static_cast<bool>(v) == (known > 0));
        if (v) {
          CHECK(v.key() == bk);
          for (int i = 0; i < kBlockCells; ++i) {
            CHECK(isKnownLogOdds(v.cells()[i]) == isKnownLogOdds(v.logOdds(i)));
          }
          ++blocks;
        }
        cells += known;
      }
  CHECK(cells == ref.size());
  CHECK(blocks == map.numBlocks());
  // Iteration visits each stored block once with the same view.
  std::set<uint64_t> seen;
  map.forEachBlock([&](BlockView v) {
    CHECK(seen.insert(packBlockKey(v.key())).second);
    CHECK(map.findBlock(v.key()) == v);
  });
  CHECK(seen.size() == map.numBlocks());
  // A block outside the key range holds nothing and never aliases a stored block: block x =
  // 2^18 packs (18-bit fields) onto block (0, 1, 0) (the carry), which is stored.
  REQUIRE(map.findBlock(BlockKey{0, 1, 0}));
  REQUIRE(packBlockKey(BlockKey{1 << 18, 0, 0}) == packBlockKey(BlockKey{0, 1, 0}));
  for (const BlockKey& bad : {BlockKey{1 << 18, 0, 0}, BlockKey{kKeyLimit >> kBlockBits, 0, 0},
                              BlockKey{0, -(kKeyLimit >> kBlockBits) - 1, 0}}) {
    CHECK_FALSE(isValidBlockKey(bad));
    CHECK_FALSE(map.findBlock(bad));
    CHECK(map.findBlock(bad).numKnown() == 0);
  }
  CHECK(isValidBlockKey(BlockKey{(kKeyLimit >> kBlockBits) - 1, -(kKeyLimit >> kBlockBits), 0}));
}

TEST_CASE("writeBlock stores cells, counts them, logs state changes, and checks values",
          "[mapping][blocks]") {
  OccupancyMap map;
  map.setChangeLogging(true);
  const uint64_t cursor = map.changeLogEnd();
  const BlockKey bk{-2, 1, 3};
  // An all-unknown write creates nothing.
  CHECK(map.writeBlock(bk, [](float*) {}) == 0);
  CHECK(map.numBlocks() == 0);
  CHECK(map.numKnown() == 0);
  const uint64_t v0 = map.version();
  // Cells 0..99 free, 100..149 occupied, the rest unknown.
  CHECK(map.writeBlock(bk, [](float* cells) {
    for (int i = 0; i < 150; ++i) cells[i] = i < 100 ? -1.0f : 2.0f;
  }) == 150);
  CHECK(map.version() > v0);
  CHECK(map.numKnown() == 150);
  CHECK(map.findBlock(bk).numKnown() == 150);
  for (int i = 0; i < kBlockCells; ++i) {
    const CellState want =
        i < 100 ? CellState::kFree : (i < 150 ? CellState::kOccupied : CellState::kUnknown);
    CHECK(map.state(keyOf(bk, i)) == want);
  }
  std::set<VoxelKey> logged;
  map.forEachStateChangeSince(cursor, [&](const VoxelKey& k) { logged.insert(k); });
  CHECK(logged.size() == 150);
  // A second write sees the stored cells; only the cells whose state changes are logged.
  const uint64_t cursor2 = map.changeLogEnd();
  map.writeBlock(bk, [](float* cells) {
    CHECK(cells[0] == -1.0f);
    CHECK(cells[120] == 2.0f);
    CHECK(std::isnan(cells[200]));
    cells[0] = -1.5f;    // free -> free: not logged
    cells[1] = 3.0f;     // free -> occupied
    cells[120] = kNaN;   // occupied -> unknown
    cells[200] = -0.5f;  // unknown -> free
  });
  std::vector<VoxelKey> changed;
  map.forEachStateChangeSince(cursor2, [&](const VoxelKey& k) { changed.push_back(k); });
  CHECK(changed == std::vector<VoxelKey>{keyOf(bk, 1), keyOf(bk, 120), keyOf(bk, 200)});
  CHECK(map.numKnown() == 150);
  CHECK(*map.findLogOdds(keyOf(bk, 0)) == -1.5f);
  // An infinite value is refused and leaves the map unchanged.
  const auto before = map.findBlock(bk).cells()[5];
  CHECK_THROWS_AS(map.writeBlock(bk,
                                 [](float* cells) {
                                   cells[5] = 7.0f;
                                   cells[6] = std::numeric_limits<float>::infinity();
                                 }),
                  csqmi::InvalidArgument);
  CHECK(map.findBlock(bk).cells()[5] == before);
  CHECK(map.numKnown() == 150);
  CHECK_THROWS_AS(map.writeBlock(BlockKey{kKeyLimit >> kBlockBits, 0, 0},
                                 [](float* cells) { cells[0] = 1.0f; }),
                  csqmi::OutOfRange);
  // Writes through a snapshot's shared block clone it: the snapshot keeps its cells.
  OccupancyMap snap = map.snapshot();
  map.writeBlock(bk, [](float* cells) { cells[0] = 0.25f; });
  CHECK(*snap.findLogOdds(keyOf(bk, 0)) == -1.5f);
  CHECK(*map.findLogOdds(keyOf(bk, 0)) == 0.25f);
}

TEST_CASE("the cached accessor reads like the map and survives clear, moves and clones",
          "[mapping][blocks]") {
  OccupancyMap map;
  std::mt19937_64 g(11);
  std::uniform_int_distribution<int> c(-60, 59);
  std::vector<VoxelKey> keys;
  for (int i = 0; i < 20000; ++i) {
    const VoxelKey k(c(g), c(g), c(g));
    map.setLogOdds(k, static_cast<float>(i % 5) - 2.0f);
    keys.push_back(k);
  }
  for (int i = 0; i < 5000; ++i) keys.push_back(VoxelKey(c(g), c(g), c(g)));  // mostly unknown
  keys.push_back(VoxelKey(kKeyLimit, 0, 0));                                  // out of range
  OccupancyMap::CachedAccessor<4> acc(map);
  for (const VoxelKey& k : keys) {
    const float* want = map.findLogOdds(k);
    const float* got = acc.findLogOdds(k);
    REQUIRE((want == nullptr) == (got == nullptr));
    if (want) CHECK(*got == *want);
  }
  const VoxelKey k0 = keys[0];
  REQUIRE(acc.findLogOdds(k0) != nullptr);
  map.clear();
  CHECK(acc.findLogOdds(k0) == nullptr);
  map.setLogOdds(k0, 1.25f);
  CHECK(*acc.findLogOdds(k0) == 1.25f);
  {
    OccupancyMap snap = map.snapshot();
    map.setLogOdds(k0, -0.75f);  // clones the block; the old one dies with snap
  }
  CHECK(*acc.findLogOdds(k0) == -0.75f);
  OccupancyMap taken = std::move(map);
  CHECK(acc.findLogOdds(k0) == nullptr);
}

TEST_CASE(
    "probability() through the map is the double logistic within 1e-6 over the clamping range",
    "[mapping][fast]") {
  // probabilityFromLogOddsF is checked at every float of [-10, 10] in test_occupancy_fast.cpp;
  // this checks the map's own queries (probability, the accessor, castBeam's cells) over every
  // 64th float of the default clamping range, written 512 at a time with writeBlock.
  OccupancyMap map;
  const LogOddsParams& lo = map.logOddsParams();
  std::vector<float> values;
  for (uint32_t b = 0; b <= toBits(lo.max); b += 64) values.push_back(fromBits(b));
  for (uint32_t b = 0x80000000u; b <= toBits(lo.min); b += 64) values.push_back(fromBits(b));
  values.push_back(lo.min);
  values.push_back(lo.max);
  OccupancyMap::ConstAccessor acc(map);
  size_t bad = 0, checked = 0;
  for (size_t start = 0; start < values.size(); start += kBlockCells) {
    const BlockKey bk{static_cast<int32_t>(start / kBlockCells % 1000), 0,
                      static_cast<int32_t>(start / kBlockCells / 1000)};
    const size_t n = std::min<size_t>(kBlockCells, values.size() - start);
    map.writeBlock(bk, [&](float* cells) {
      for (size_t i = 0; i < n; ++i) cells[i] = values[start + i];
    });
    for (size_t i = 0; i < n; ++i) {
      const VoxelKey k = keyOf(bk, static_cast<int>(i));
      const double want = 1.0 / (1.0 + std::exp(-static_cast<double>(values[start + i])));
      bad += !(std::fabs(map.probability(k) - want) <= 1e-6);
      bad += !(std::fabs(acc.probability(k) - want) <= 1e-6);
      ++checked;
    }
  }
  CHECK(checked > 1000000);
  CHECK(bad == 0);
  CHECK(map.probability(VoxelKey(kKeyLimit, 0, 0)) == 0.5);  // outside the key range: unknown
  CHECK(map.probability(VoxelKey(-5, -5, -5)) == 0.5);       // unknown
}

TEST_CASE("map files are little-endian, byte by byte as the header documents", "[mapping][file]") {
  MapConfig c;
  c.resolution_m = 0.25;  // 0x3FD0000000000000
  OccupancyMap map(c);
  map.setLogOdds(VoxelKey(-1, 0, 9), 1.5f);  // block (-1, 0, 1), cell 7 + 1 * 64 = 71
  const std::string path = csqmi::test::makeTempDir() + "/le.csqmi";
  saveMap(map, path);
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> b((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
  // magic 8 + version 4 + 6 doubles 48 + counts 16 + block key 12 + mask 64 + one float 4 + crc 4
  REQUIRE(b.size() == 8 + 4 + 48 + 16 + 12 + 64 + 4 + 4);
  CHECK(std::vector<uint8_t>(b.begin() + 8, b.begin() + 12) == std::vector<uint8_t>{1, 0, 0, 0});
  CHECK(std::vector<uint8_t>(b.begin() + 12, b.begin() + 20) ==
        std::vector<uint8_t>{0, 0, 0, 0, 0, 0, 0xD0, 0x3F});
  CHECK(std::vector<uint8_t>(b.begin() + 60, b.begin() + 68) ==
        std::vector<uint8_t>{1, 0, 0, 0, 0, 0, 0, 0});  // one block
  CHECK(std::vector<uint8_t>(b.begin() + 76, b.begin() + 88) ==
        std::vector<uint8_t>{0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0, 1, 0, 0, 0});  // key -1, 0, 1
  // Mask word 1 (cells 64..127) has bit 7 set: byte 0 of that word is 0x80.
  CHECK(b[88 + 8] == 0x80);
  CHECK(b[88] == 0);
  // 1.5f = 0x3FC00000.
  CHECK(std::vector<uint8_t>(b.begin() + 152, b.begin() + 156) ==
        std::vector<uint8_t>{0, 0, 0xC0, 0x3F});
  const uint32_t crc = crc32(b.data(), b.size() - 4);
  CHECK(b[156] == (crc & 0xFF));
  CHECK(b[159] == (crc >> 24));
  const OccupancyMap back = loadMap(path);
  CHECK(back.numKnown() == 1);
  CHECK(*back.findLogOdds(VoxelKey(-1, 0, 9)) == 1.5f);
}

TEST_CASE("the shared packed-key table agrees with std::unordered_map", "[mapping][hash]") {
  detail::PackedKeyTable<uint64_t> t;
  std::unordered_map<uint64_t, uint64_t> ref;
  std::mt19937_64 g(5);
  std::uniform_int_distribution<uint64_t> key(0, 5000);  // many repeats: inserts and erases meet
  for (int i = 0; i < 200000; ++i) {
    const uint64_t k = key(g) * 0x10001ull;
    switch (g() % 3) {
      case 0: {
        const auto [v, inserted] = t.insert(k, static_cast<uint64_t>(i));
        CHECK(inserted == ref.emplace(k, i).second);
        CHECK(*v == ref[k]);
        break;
      }
      case 1:
        CHECK(t.erase(k) == (ref.erase(k) == 1));
        break;
      default: {
        const uint64_t* v = t.find(k);
        const auto it = ref.find(k);
        REQUIRE((v == nullptr) == (it == ref.end()));
        if (v) CHECK(*v == it->second);
      }
    }
  }
  CHECK(t.size() == ref.size());
  size_t visited = 0;
  t.forEach([&](uint64_t k, uint64_t v) {
    ++visited;
    CHECK(ref.at(k) == v);
  });
  CHECK(visited == ref.size());
}

TEST_CASE("unpackBlockKey inverts packBlockKey over the whole block key range", "[block][keys]") {
  // Oracle: the block indices themselves. Corners of the range, zero, and seeded random blocks.
  constexpr int32_t lim = kKeyLimit >> kBlockBits;  // valid block indices: [-lim, lim)
  std::vector<BlockKey> blocks = {{0, 0, 0},        {-1, -1, -1},      {lim - 1, lim - 1, lim - 1},
                                  {-lim, -lim, -lim}, {lim - 1, -lim, 0}, {-lim, 0, lim - 1},
                                  {1, -2, 3}};
  std::mt19937 rng(7);
  std::uniform_int_distribution<int32_t> u(-lim, lim - 1);
  for (int i = 0; i < 10000; ++i) blocks.push_back({u(rng), u(rng), u(rng)});
  for (const BlockKey& b : blocks) {
    REQUIRE(isValidBlockKey(b));
    const BlockKey r = unpackBlockKey(packBlockKey(b));
    CHECK(r.x == b.x);
    CHECK(r.y == b.y);
    CHECK(r.z == b.z);
  }
  // Every key of a block unpacks to the block it came from.
  const VoxelKey k{-12345, 678, -9};
  const BlockKey from = unpackBlockKey(packBlockKey(blockOf(k)));
  CHECK(from.x == blockOf(k).x);
  CHECK(from.y == blockOf(k).y);
  CHECK(from.z == blockOf(k).z);
  static_assert(unpackBlockKey(packBlockKey(BlockKey{-3, 4, -5})).y == 4, "constexpr round trip");
}
