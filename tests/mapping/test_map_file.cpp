#include <catch2/catch.hpp>
#include <fstream>
#include <iterator>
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
