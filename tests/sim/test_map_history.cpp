// The map history (sim::MapHistoryRecorder, map_history.bin). Oracle: the map itself, copied
// after every batch of writes; the history's state of every cell at each recorded time must equal
// the copy's, and the file must read back to the same history. Bad files are errors naming them.
#include <unistd.h>
#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <unordered_map>

#include "csqmi/core/error.hpp"
#include "csqmi/sim/map_history.hpp"

using namespace csqmi;
namespace sm = csqmi::sim;
namespace mp = csqmi::mapping;

namespace {
std::string tempPath(const char* name) {
  return std::string("/tmp/csqmi_test_map_history_") + std::to_string(::getpid()) + "_" + name;
}
// Every known cell's state, by packed key.
std::unordered_map<uint64_t, mp::CellState> statesOf(const mp::OccupancyMap& m) {
  std::unordered_map<uint64_t, mp::CellState> s;
  m.forEachKnown([&](const mp::VoxelKey& k, float v) { s[mp::packKey(k)] = m.stateOfLogOdds(v); });
  return s;
}
}  // namespace

TEST_CASE("the map history replays every cell's state at every recorded time", "[sim][history]") {
  mp::MapConfig mc;
  mc.resolution_m = 0.1;
  mp::OccupancyMap map(mc);
  map.setLogOdds(mp::VoxelKey(-3, 2, 1), 2.0f);  // known before recording starts: known at t0
  sm::MapHistoryRecorder rec(map, 0.5);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> coord(-6, 5);
  std::bernoulli_distribution hit(0.35);
  std::vector<double> times;
  std::vector<std::unordered_map<uint64_t, mp::CellState>> truth;
  times.push_back(0.5);
  truth.push_back(statesOf(map));
  double t = 0.5;
  for (int frame = 0; frame < 60; ++frame) {
    t += 0.25;
    // Several writes per frame, some to the same cell (hits and misses: cells flip).
    for (int w = 0; w < 40; ++w) {
      // Some frames are recorded in two calls at the same time (merged into one record).
      if (w == 20 && frame % 7 == 3) rec.record(map, t);
      const mp::VoxelKey k(coord(rng), coord(rng), coord(rng) / 3);
      if (hit(rng)) {
        (void)map.integrateHit(k);
      } else {
        (void)map.integrateMiss(k);
      }
    }
    rec.record(map, t);
    times.push_back(t);
    truth.push_back(statesOf(map));
  }
  const sm::MapHistory& h = rec.history();
  REQUIRE_NOTHROW(h.validate());
  CHECK(h.flip_cell.size() > 20);  // the test exercises flips
  for (size_t f = 0; f < times.size(); ++f) {
    INFO("time " << times[f]);
    const std::vector<uint8_t> occ = h.occupiedAt(times[f]);
    size_t known = 0, occupied = 0;
    for (size_t i = 0; i < h.keys.size(); ++i) {
      const auto it = truth[f].find(mp::packKey(h.keys[i]));
      const bool is_known = h.timesUpTo(times[f]) > h.known_at[i];
      CHECK(is_known == (it != truth[f].end()));
      if (it != truth[f].end()) CHECK((occ[i] == 1) == (it->second == mp::CellState::kOccupied));
      known += is_known;
      occupied += occ[i];
    }
    CHECK(known == truth[f].size());
    const sm::MapHistory::Counts c = h.countsAt(times[f]);
    CHECK(c.known == known);
    CHECK(c.occupied == occupied);
    // Between two recordings the state is the earlier one's.
    if (f + 1 < times.size()) CHECK(h.countsAt(times[f] + 0.1).known == known);
  }
  CHECK(h.countsAt(0.4).known == 0);  // before the first recording

  const std::string path = tempPath("roundtrip.bin");
  sm::writeMapHistory(h, path);
  const sm::MapHistory back = sm::readMapHistory(path);
  CHECK(back.resolution_m == h.resolution_m);
  CHECK(back.times_s == h.times_s);
  CHECK(back.keys == h.keys);
  CHECK(back.known_at == h.known_at);
  CHECK(back.first_occupied == h.first_occupied);
  CHECK(back.flip_cell == h.flip_cell);
  CHECK(back.flip_at == h.flip_at);
  std::remove(path.c_str());
}

TEST_CASE("the map history recorder needs the map's change log", "[sim][history]") {
  mp::OccupancyMap map(mp::MapConfig{});
  sm::MapHistoryRecorder rec(map);
  CHECK(map.changeLogging());
  (void)map.integrateHit(mp::VoxelKey(1, 1, 1));
  rec.record(map, 1.0);
  (void)map.integrateHit(mp::VoxelKey(2, 1, 1));
  map.trimChangeLog(map.changeLogEnd());  // trimmed past the recorder
  CHECK_THROWS_AS(rec.record(map, 2.0), InvalidArgument);
  mp::OccupancyMap m2(mp::MapConfig{});
  sm::MapHistoryRecorder r2(m2);
  (void)m2.integrateHit(mp::VoxelKey(1, 1, 1));
  r2.record(m2, 2.0);
  (void)m2.integrateMiss(mp::VoxelKey(3, 1, 1));
  CHECK_THROWS_AS(r2.record(m2, 1.0), InvalidArgument);  // time goes back
}

TEST_CASE("a bad map_history.bin is an error naming the file", "[sim][history]") {
  mp::OccupancyMap map(mp::MapConfig{});
  sm::MapHistoryRecorder rec(map);
  for (int i = 0; i < 10; ++i) {
    (void)map.integrateHit(mp::VoxelKey(i, 0, 0));
    rec.record(map, i);
  }
  const std::string path = tempPath("bad.bin");
  sm::writeMapHistory(rec.history(), path);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  auto writeBytes = [&](const std::string& b) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
  };
  auto messageOf = [&]() -> std::string {
    try {
      (void)sm::readMapHistory(path);
    } catch (const ParseError& e) {
      return e.what();
    }
    return "";
  };
  writeBytes(bytes.substr(0, bytes.size() - 3));  // truncated
  CHECK_THAT(messageOf(), Catch::Contains(path) && Catch::Contains("truncated"));
  std::string magic = bytes;
  magic[0] = 'X';
  writeBytes(magic);
  CHECK_THAT(messageOf(), Catch::Contains("magic"));
  std::string version = bytes;
  version[8] = 9;
  writeBytes(version);
  CHECK_THAT(messageOf(), Catch::Contains("version 9"));
  std::string known = bytes;
  // The first known_at entry (after 48 header bytes, 10 times and 3 x 10 keys) out of range.
  known[48 + 10 * 8 + 3 * 10 * 4] = 100;
  writeBytes(known);
  CHECK_THAT(messageOf(), Catch::Contains("known_at out of range"));
  writeBytes(bytes + "x");
  CHECK_THAT(messageOf(), Catch::Contains("after the last section"));
  std::remove(path.c_str());
  CHECK_THROWS_AS(sm::readMapHistory(path), IoError);
}
