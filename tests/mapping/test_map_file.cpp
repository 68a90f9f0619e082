#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/map_file.hpp"
#include "test_support.hpp"

using namespace csqmi::mapping;

namespace {
std::vector<char> readAll(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void writeAll(const std::string& p, const std::vector<char>& d) {
  std::ofstream out(p, std::ios::binary);
  out.write(d.data(), static_cast<std::streamsize>(d.size()));
}
}  // namespace

TEST_CASE("CRC-32 matches the IEEE check value") {
  // The standard check value of CRC-32/ISO-HDLC (zlib's crc32) for "123456789".
  CHECK(crc32("123456789", 9) == 0xCBF43926u);
}

TEST_CASE("save/load round trip is exact") {
  auto& g = csqmi::test::rng();
  MapConfig cfg;
  cfg.resolution_m = 0.05;
  cfg.occupancy.prob_hit = 0.8;
  OccupancyMap map(cfg);
  for (int i = 0; i < 50000; ++i) {
    map.setLogOdds(VoxelKey(static_cast<int32_t>(csqmi::test::uniform(g, -300, 300)),
                            static_cast<int32_t>(csqmi::test::uniform(g, -300, 300)),
                            static_cast<int32_t>(csqmi::test::uniform(g, -20, 20))),
                   static_cast<float>(csqmi::test::uniform(g, -2, 3.5)));
  }
  const std::string dir = csqmi::test::makeTempDir();
  const std::string path = dir + "/m.csqmi";
  saveMap(map, path);
  const OccupancyMap back = loadMap(path);
  CHECK(back.resolution() == 0.05);
  CHECK(back.config().occupancy.prob_hit == 0.8);
  REQUIRE(back.numKnown() == map.numKnown());
  map.forEachKnown([&](const VoxelKey& k, float v) {
    const auto b = back.logOdds(k);
    REQUIRE(b.has_value());
    REQUIRE(*b == v);  // bit-exact
  });
}

TEST_CASE("corrupted, truncated and foreign map files are rejected with the file named") {
  OccupancyMap map;
  for (int i = 0; i < 1000; ++i) map.setLogOdds(VoxelKey(i, i % 7, 0), 0.5f);
  const std::string dir = csqmi::test::makeTempDir();
  const std::string path = dir + "/m.csqmi";
  saveMap(map, path);
  const std::vector<char> good = readAll(path);

  std::vector<char> flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  writeAll(dir + "/flipped.csqmi", flipped);
  CHECK_THROWS_WITH(loadMap(dir + "/flipped.csqmi"),
                    Catch::Contains("flipped.csqmi") && Catch::Contains("checksum"));

  std::vector<char> cut(good.begin(), good.begin() + static_cast<long>(good.size() / 3));
  writeAll(dir + "/cut.csqmi", cut);
  CHECK_THROWS_AS(loadMap(dir + "/cut.csqmi"), csqmi::ParseError);

  writeAll(dir + "/foreign.csqmi", std::vector<char>{'#', ' ', 'O', 'c', 't', 'o', 'm', 'a', 'p'});
  CHECK_THROWS_WITH(loadMap(dir + "/foreign.csqmi"), Catch::Contains("not a csqmi map file"));
  CHECK_THROWS_AS(loadMap(dir + "/missing.csqmi"), csqmi::IoError);
}

namespace {
// A map file built byte by byte from the layout in map_file.hpp (not by saveMap), with a correct
// CRC-32 so that the parser behind the checksum is reached.
struct RawMap {
  std::vector<char> b;
  template <class T>
  RawMap& put(T v) {
    char tmp[sizeof(T)];
    std::memcpy(tmp, &v, sizeof(T));  // little-endian host (x86), as the format
    b.insert(b.end(), tmp, tmp + sizeof(T));
    return *this;
  }
  RawMap& header(double resolution, uint64_t blocks, uint64_t known) {
    for (char c : std::string("CSQMIMAP")) b.push_back(c);
    put<uint32_t>(1).put<double>(resolution);
    for (double p : {0.7, 0.4, 0.1192, 0.971, 0.5}) put<double>(p);
    return put<uint64_t>(blocks).put<uint64_t>(known);
  }
  RawMap& block(int32_t x, int32_t y, int32_t z, uint64_t mask0) {
    put<int32_t>(x).put<int32_t>(y).put<int32_t>(z).put<uint64_t>(mask0);
    for (int i = 1; i < 8; ++i) put<uint64_t>(0);
    return *this;
  }
  std::vector<char> sealed() const {
    std::vector<char> out = b;
    const uint32_t crc = crc32(out.data(), out.size());
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>(crc >> (8 * i)));
    return out;
  }
};
}  // namespace

TEST_CASE("map files past the checksum: every bad field is named", "[map_file][errors]") {
  const std::string dir = csqmi::test::makeTempDir();
  const std::string path = dir + "/raw.csqmi";
  auto expectError = [&](const std::vector<char>& bytes, const char* problem) {
    writeAll(path, bytes);
    CHECK_THROWS_WITH(loadMap(path), Catch::Contains(path) && Catch::Contains(problem));
  };
  // The hand-built good file: one block with cells 0 and 1 known (0.85, -0.4).
  const std::vector<char> good =
      RawMap().header(0.1, 1, 2).block(0, 0, 0, 3).put<float>(0.85f).put<float>(-0.4f).sealed();
  writeAll(path, good);
  const OccupancyMap m = loadMap(path);
  CHECK(m.numKnown() == 2);
  CHECK(m.logOdds(VoxelKey(0, 0, 0)) == 0.85f);
  CHECK(m.logOdds(VoxelKey(1, 0, 0)) == -0.4f);

  SECTION("a directory") {
    CHECK_THROWS_AS(loadMap(dir), csqmi::IoError);
    CHECK_THROWS_WITH(loadMap(dir), Catch::Contains(dir) && Catch::Contains("is a directory"));
  }
  SECTION("empty") { expectError({}, "not a csqmi map file"); }
  SECTION("NaN and zero resolution") {
    expectError(RawMap().header(std::nan(""), 0, 0).sealed(), "invalid header");
    expectError(RawMap().header(0.0, 0, 0).sealed(), "invalid header");
  }
  SECTION("a block count far beyond the file size does not allocate for it") {
    expectError(RawMap().header(0.1, uint64_t{1} << 62, 0).sealed(),
                "block count 4611686018427387904 exceeds the file size");
  }
  SECTION("a known-cell count that disagrees with the blocks") {
    expectError(
        RawMap().header(0.1, 1, 5).block(0, 0, 0, 3).put<float>(0.85f).put<float>(-0.4f).sealed(),
        "header declares 5 known cells, blocks hold 2");
  }
  SECTION("non-finite log-odds") {
    expectError(RawMap()
                    .header(0.1, 1, 2)
                    .block(0, 0, 0, 3)
                    .put<float>(0.85f)
                    .put<float>(std::numeric_limits<float>::infinity())
                    .sealed(),
                "non-finite log-odds");
  }
  SECTION("a block key outside the key range") {
    expectError(RawMap().header(0.1, 1, 1).block(INT32_MAX, 0, 0, 1).put<float>(1.0f).sealed(),
                "block key out of range");
  }
  SECTION("a duplicate block") {
    expectError(RawMap()
                    .header(0.1, 2, 2)
                    .block(1, 2, 3, 1)
                    .put<float>(1.0f)
                    .block(1, 2, 3, 1)
                    .put<float>(1.0f)
                    .sealed(),
                "duplicate block");
  }
  SECTION("truncated inside a block, and bytes after the last block") {
    expectError(RawMap().header(0.1, 1, 2).block(0, 0, 0, 3).put<float>(0.85f).sealed(),
                "truncated map file: cell log-odds");
    expectError(RawMap()
                    .header(0.1, 1, 2)
                    .block(0, 0, 0, 3)
                    .put<float>(0.85f)
                    .put<float>(-0.4f)
                    .put<uint32_t>(7)
                    .sealed(),
                "4 unexpected bytes after the last block");
  }
}
