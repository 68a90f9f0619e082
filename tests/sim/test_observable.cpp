// The observable mask (issue 7, item 4) against a brute force on a tiny room: grid poses
// enumerated by hand, pinhole rays written out here, cells walked with mapping::forEachBeamCell
// over the truth, the mask's rules restated; plus threads, the cache file and the PCD.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/io/pcd.hpp"
#include "csqmi/mapping/ray_traversal.hpp"
#include "csqmi/sim/observable.hpp"
#include "sim_scenes.hpp"
#include "test_support.hpp"

using namespace csqmi;
using namespace csqmi::sim;
using namespace csqmi::sim::test;
using mapping::VoxelKey;

namespace {
constexpr double kDeg = M_PI / 180.0;

/// A room 2.0 x 1.5 x 1.2 m at 0.1 m: free keys [0, 19] x [0, 14] x [0, 11], occupied walls;
/// an unknown pillar x, y in [0.9, 1.1] over the full height; an unknown 3 x 3 patch in the
/// +x wall (rays through it stop at unknown cells).
World tinyRoom() {
  mapping::OccupancyMap m = boxRoomMap(0.1, VoxelKey(0, 0, 0), VoxelKey(19, 14, 11));
  for (int z = 0; z <= 11; ++z)
    for (int y = 9; y <= 10; ++y)
      for (int x = 9; x <= 10; ++x) m.eraseCell(VoxelKey(x, y, z));
  for (int z = 4; z <= 6; ++z)
    for (int y = 5; y <= 7; ++y) m.eraseCell(VoxelKey(20, y, z));
  return World::fromMap(m, "tiny room", noFill());
}

planning::RobotModel smallRobot() {
  planning::RobotModel r = planning::RobotModel::ground(0.5);
  r.body.shape = planning::BodyShape::kCylinder;
  r.body.radius_m = 0.15;  // + 0.05 margin: 0.2 m
  r.body.margin_m = 0.05;
  r.body.clearance_m = 0.1;
  r.body.height_m = 0.8;
  r.mount = SensorMount{};  // level, 0.5 m above the base
  r.mount.R_t_S = Eigen::Vector3d(0, 0, 0.5);
  return r;
}

SensorConfig smallSensor() {
  SensorConfig s;
  s.width_px = 16;
  s.height_px = 12;
  s.min_range_m = 0.4;  // some rays towards the pillar end nearer than that
  return s;
}

ObservableConfig tinyConfig() {
  ObservableConfig c;
  c.grid.spacing_m = 0.25;
  c.grid_spacing_m = 0.5;
  c.yaw_count = 4;
  return c;
}

/// The mask's rules, restated, with mapping::forEachBeamCell over World::truth.
std::set<VoxelKey> bruteForceMask(const World& w,
                                  const std::vector<std::pair<Eigen::Vector2d, double>>& poses,
                                  double sensor_z, const SensorConfig& sc) {
  std::set<VoxelKey> out;
  const int W = sc.width_px, H = sc.height_px;
  const double fx = (W / 2.0) / std::tan(sc.horizontal_fov_deg / 2 * kDeg);
  const double fy = (H / 2.0) / std::tan(sc.vertical_fov_deg / 2 * kDeg);
  const double res = w.resolution();
  for (const auto& [xy, yaw] : poses) {
    const OpticalPose T = levelCamera(Eigen::Vector3d(xy.x(), xy.y(), sensor_z), yaw);
    const Eigen::Vector3d o = T.position();
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const Eigen::Vector3d d =
            T.T_W_C().linear() *
            Eigen::Vector3d((u - (W - 1) / 2.0) / fx, (v - (H - 1) / 2.0) / fy, 1.0).normalized();
        std::vector<VoxelKey> free_cells;
        bool hit = false, hit_occupied = false;
        double t0h = 0, t1h = 0;
        VoxelKey hk;
        // Walk far (the room is closed) so that the hit cell's exit is not capped.
        mapping::forEachBeamCell(o, d, 100.0, res, [&](const VoxelKey& k, double t0, double t1) {
          const Truth t = w.truth(k);
          if (t == Truth::kFree) {
            if (t0 < sc.max_range_m) free_cells.push_back(k);
            return t0 < sc.max_range_m;
          }
          hit = t0 < sc.max_range_m;
          hit_occupied = t == Truth::kOccupied;
          t0h = t0;
          t1h = t1;
          hk = k;
          return false;
        });
        const double r = t0h + 0.5 * std::min(res, t1h - t0h);
        if (hit && r < sc.max_range_m) {
          if (r < sc.min_range_m) continue;  // NaN: nothing integrated
          if (hit_occupied) out.insert(hk);
        }
        for (const VoxelKey& k : free_cells) out.insert(k);
      }
  }
  return out;
}

std::set<VoxelKey> asSet(const ObservableMask& m) {
  std::set<VoxelKey> s;
  for (uint64_t c : m.cells) s.insert(mapping::unpackKey(c));
  return s;
}
}  // namespace

TEST_CASE("observable: the grid poses of a tiny room, by hand", "[observable]") {
  const World w = tinyRoom();
  const std::vector<RobotPose> poses = observablePoses(w, smallRobot(), tinyConfig());
  // Lattice x, y = (i + 0.5) 0.25 every second point: 0.125, 0.625, 1.125, 1.625 (x) and 0.125,
  // 0.625, 1.125 (y); a disc of 0.2 m fits 0.2 m from the walls (x in (0.2, 1.8), y in (0.2,
  // 1.3)) and not on the pillar (1.125, 1.125). Four headings each.
  const std::vector<std::pair<double, double>> xy{
      {0.625, 0.625}, {1.125, 0.625}, {1.625, 0.625}, {0.625, 1.125}, {1.625, 1.125}};
  const double yaws[4] = {0.0, M_PI / 2, M_PI, -M_PI / 2};
  REQUIRE(poses.size() == xy.size() * 4);
  for (size_t n = 0; n < poses.size(); ++n) {
    CHECK(poses[n].x == Approx(xy[n / 4].first));
    CHECK(poses[n].y == Approx(xy[n / 4].second));
    CHECK(poses[n].z == 0.0);
    CHECK(poses[n].yaw_rad == Approx(yaws[n % 4]).margin(1e-12));
  }
}

TEST_CASE("observable: the mask equals a brute force on a tiny room", "[observable]") {
  const World w = tinyRoom();
  const SensorConfig sc = smallSensor();
  ObservableStats st;
  const ObservableMask mask = computeObservable(w, smallRobot(), sc, tinyConfig(), &st);
  std::vector<std::pair<Eigen::Vector2d, double>> hand;
  for (const auto& p : std::vector<Eigen::Vector2d>{
           {0.625, 0.625}, {1.125, 0.625}, {1.625, 0.625}, {0.625, 1.125}, {1.625, 1.125}})
    for (double yaw : {0.0, M_PI / 2, M_PI, -M_PI / 2}) hand.emplace_back(p, yaw);
  const std::set<VoxelKey> expected = bruteForceMask(w, hand, 0.5, sc);
  CHECK(asSet(mask) == expected);
  CHECK(st.grid_poses == 20u);
  CHECK(st.rays == 20u * 16u * 12u);
  CHECK(mask.num_poses == 20u);
  CHECK(mask.resolution_m == 0.1);
  REQUIRE(std::is_sorted(mask.cells.begin(), mask.cells.end()));
  CHECK(std::adjacent_find(mask.cells.begin(), mask.cells.end()) == mask.cells.end());
  // Only known cells, with their truth; some of each; the unknown pillar and patch never.
  size_t occ = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    const Truth t = w.truth(mapping::unpackKey(mask.cells[i]));
    REQUIRE(t != Truth::kUnknown);
    CHECK(mask.occupied[i] == (t == Truth::kOccupied ? 1 : 0));
    occ += mask.occupied[i];
  }
  CHECK(occ == mask.numOccupied());
  CHECK(occ > 50u);
  CHECK(mask.numFree() > 500u);
  CHECK_FALSE(mask.contains(VoxelKey(9, 9, 5)));
  CHECK_FALSE(mask.contains(VoxelKey(20, 6, 5)));
  // Min range: a ray whose sensed range is below it adds nothing. With 1.2 m many free cells near
  // the walls are seen only by such rays, so the mask shrinks; the brute force agrees throughout.
  SensorConfig no_min = sc, far_min = sc;
  no_min.min_range_m = 0.0;
  far_min.min_range_m = 1.2;
  const ObservableMask bigger = computeObservable(w, smallRobot(), no_min, tinyConfig());
  const ObservableMask smaller = computeObservable(w, smallRobot(), far_min, tinyConfig());
  CHECK(asSet(bigger) == bruteForceMask(w, hand, 0.5, no_min));
  CHECK(asSet(smaller) == bruteForceMask(w, hand, 0.5, far_min));
  CHECK(smaller.size() < bigger.size());
  CHECK(mask.size() <= bigger.size());
  // The same from the explicit poses.
  const std::vector<RobotPose> poses = observablePoses(w, smallRobot(), tinyConfig());
  CHECK(observableFromPoses(w, smallRobot(), sc, poses).cells == mask.cells);
}

TEST_CASE("observable: the mask does not depend on the thread count", "[observable][threads]") {
  const World w = World::fromMap(boxRoomMap(0.08, VoxelKey(-20, -15, 0), VoxelKey(25, 18, 30)),
                                 "room", noFill());
  ObservableConfig c;
  c.yaw_count = 3;
  c.num_threads = 1;
  SensorConfig sc;
  sc.width_px = 40;
  sc.height_px = 30;
  const ObservableMask one = computeObservable(w, planning::RobotModel::ground(0.5), sc, c);
  c.num_threads = 2;
  c.grid.num_threads = 2;
  const ObservableMask two = computeObservable(w, planning::RobotModel::ground(0.5), sc, c);
  CHECK(one.cells == two.cells);
  CHECK(one.occupied == two.occupied);
  CHECK(one.num_poses > 20u);
  // An aerial robot flies levels 0.5, 1.0, 1.5, 2.0 (2.5 would hit the ceiling at 2.48).
  const ObservableMask aerial = computeObservable(w, planning::RobotModel::aerial(), sc, c);
  CHECK(aerial.size() > one.size());
}

TEST_CASE("observable: the cache round-trips, detects corruption and keys every input",
          "[observable][cache]") {
  const World w = tinyRoom();
  const planning::RobotModel robot = smallRobot();
  const SensorConfig sc = smallSensor();
  const ObservableConfig cfg = tinyConfig();
  const std::string dir = csqmi::test::makeTempDir("csqmi_sim_cache") + "/cache";
  ObservableStats st;
  const ObservableMask first = loadOrComputeObservable(w, robot, sc, cfg, dir, &st);
  CHECK_FALSE(st.from_cache);
  const std::string file = dir + "/" + observableCacheFile(observableCacheKey(w, robot, sc, cfg));
  REQUIRE(std::filesystem::exists(file));
  const ObservableMask second = loadOrComputeObservable(w, robot, sc, cfg, dir, &st);
  CHECK(st.from_cache);
  CHECK(second.cells == first.cells);
  CHECK(second.occupied == first.occupied);
  CHECK(second.cache_key == first.cache_key);
  CHECK(second.num_poses == first.num_poses);
  CHECK(second.resolution_m == first.resolution_m);
  // Corrupt one byte: the loader refuses it, loadOrCompute recomputes and rewrites.
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::string bad = bytes;
  bad[bad.size() / 2] = static_cast<char>(bad[bad.size() / 2] ^ 0x5A);
  std::ofstream(file, std::ios::binary).write(bad.data(), static_cast<std::streamsize>(bad.size()));
  CHECK_THROWS_AS(loadObservable(file), ParseError);
  const ObservableMask third = loadOrComputeObservable(w, robot, sc, cfg, dir, &st);
  CHECK_FALSE(st.from_cache);
  CHECK(third.cells == first.cells);
  CHECK_NOTHROW(loadObservable(file));
  std::ofstream(file, std::ios::binary).write(bytes.data(), 20);  // truncated
  CHECK_THROWS_AS(loadObservable(file), ParseError);
  std::ofstream(file, std::ios::binary) << "garbage that is no mask";
  CHECK_THROWS_AS(loadObservable(file), ParseError);
  CHECK_THROWS_AS(loadObservable(dir + "/missing.bin"), IoError);
  // The key: every geometric input changes it; threads and noise do not.
  const uint64_t k = observableCacheKey(w, robot, sc, cfg);
  planning::RobotModel r2 = robot;
  r2.body.radius_m = 0.16;
  CHECK(observableCacheKey(w, r2, sc, cfg) != k);
  r2 = robot;
  r2.mount.R_t_S.z() = 0.6;
  CHECK(observableCacheKey(w, r2, sc, cfg) != k);
  SensorConfig s2 = sc;
  s2.max_range_m = 4.0;
  CHECK(observableCacheKey(w, robot, s2, cfg) != k);
  s2 = sc;
  s2.range_noise_sigma_m = 0.2;
  s2.seed = 99;
  CHECK(observableCacheKey(w, robot, s2, cfg) == k);
  ObservableConfig c2 = cfg;
  c2.yaw_count = 5;
  CHECK(observableCacheKey(w, robot, sc, c2) != k);
  c2 = cfg;
  c2.num_threads = 7;
  CHECK(observableCacheKey(w, robot, sc, c2) == k);
  mapping::OccupancyMap m = boxRoomMap(0.1, VoxelKey(0, 0, 0), VoxelKey(19, 14, 11));
  CHECK(observableCacheKey(World::fromMap(m, "x", noFill()), robot, sc, cfg) != k);
}

TEST_CASE("observable: a mask maps to a coarser grid, and writes its PCD", "[observable]") {
  ObservableMask m;
  m.resolution_m = 0.05;
  // 0.05 m cells 0 and 1 share the 0.1 m cell 0; cell 2 is in 0.1 m cell 1; cell -1 in -1.
  for (const VoxelKey& k : {VoxelKey(-1, 0, 0), VoxelKey(0, 0, 0), VoxelKey(1, 0, 0),
                            VoxelKey(2, 0, 0), VoxelKey(2, 3, 1)})
    m.cells.push_back(mapping::packKey(k));
  std::sort(m.cells.begin(), m.cells.end());
  m.occupied.assign(m.cells.size(), 0);
  for (size_t i = 0; i < m.cells.size(); ++i)
    if (mapping::unpackKey(m.cells[i]) == VoxelKey(1, 0, 0)) m.occupied[i] = 1;
  const ObservableMask c = m.atResolution(0.1);
  CHECK(c.resolution_m == 0.1);
  CHECK(asSet(c) == std::set<VoxelKey>{VoxelKey(-1, 0, 0), VoxelKey(0, 0, 0), VoxelKey(1, 0, 0),
                                       VoxelKey(1, 1, 0)});
  CHECK(c.numOccupied() == 1u);
  CHECK(c.contains(VoxelKey(0, 0, 0)));
  for (size_t i = 0; i < c.size(); ++i)
    CHECK(c.occupied[i] == (mapping::unpackKey(c.cells[i]) == VoxelKey(0, 0, 0) ? 1 : 0));
  CHECK_THROWS_AS(m.atResolution(0.0), InvalidArgument);

  const std::string path = csqmi::test::makeTempDir("csqmi_sim_mask_pcd") + "/observable.pcd";
  writeObservablePcd(m, path);
  const io::PcdCloud cloud = io::readPcd(path);
  CHECK(cloud.header.fieldIndex("occupied") >= 0);
  REQUIRE(cloud.points.size() == m.size());
  for (size_t i = 0; i < m.size(); ++i) {
    const Eigen::Vector3d c0 = mapping::keyToCenter(mapping::unpackKey(m.cells[i]), 0.05);
    CHECK((cloud.points[i].cast<double>() - c0).norm() < 1e-6);
  }
}

TEST_CASE("observable: bad configurations name their fields", "[observable][errors]") {
  ObservableConfig c;
  c.grid_spacing_m = 0.3;  // not a multiple of 0.125
  c.yaw_count = 0;
  try {
    c.validate();
    FAIL("no throw");
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    CHECK(what.find("grid_spacing_m") != std::string::npos);
    CHECK(what.find("yaw_count") != std::string::npos);
  }
  c = ObservableConfig{};
  c.grid.spacing_m = -1.0;
  CHECK_THROWS_AS(c.validate(), InvalidArgument);
}

TEST_CASE("observable: the cache file's fields are little-endian on any host (hand-worked bytes)",
          "[observable][cache]") {
  ObservableMask m;
  m.resolution_m = 0.05;  // 0x3FA999999999999A
  m.cache_key = 0x0102030405060708ull;
  m.num_poses = 0x1122;
  m.cells = {5, 300};   // deltas 5 and 295: varints 05, A7 02
  m.occupied = {0, 1};  // bit 1 of the first bit byte
  const std::string path = csqmi::test::makeTempDir("csqmi_sim_mask_le") + "/mask.bin";
  saveObservable(m, path);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::string expected_body = std::string("CSQMIOBS", 8) +
                                    std::string("\x01\x00\x00\x00", 4) +                  // version
                                    std::string("\x08\x07\x06\x05\x04\x03\x02\x01", 8) +  // key
                                    std::string("\x9A\x99\x99\x99\x99\x99\xA9\x3F", 8) +  // 0.05
                                    std::string("\x22\x11\x00\x00\x00\x00\x00\x00", 8) +  // poses
                                    std::string("\x02\x00\x00\x00\x00\x00\x00\x00", 8) +  // cells
                                    std::string("\x05\xA7\x02", 3) + std::string("\x02", 1);
  REQUIRE(bytes.size() == expected_body.size() + 8);
  CHECK(bytes.substr(0, expected_body.size()) == expected_body);
  // The checksum: FNV-1a (prime 0x100000001B3) from the format's offset basis, little-endian.
  uint64_t h = 0x0B5E7AB1Eull;
  for (const char c : expected_body) {
    h ^= static_cast<uint8_t>(c);
    h *= 0x100000001B3ull;
  }
  for (int i = 0; i < 8; ++i) {
    CHECK(static_cast<uint8_t>(bytes[expected_body.size() + i]) == ((h >> (8 * i)) & 0xFF));
  }
  // And a file built from those bytes alone reads back as the mask.
  std::string hand = expected_body;
  for (int i = 0; i < 8; ++i) hand.push_back(static_cast<char>((h >> (8 * i)) & 0xFF));
  const std::string hand_path = path + ".hand";
  std::ofstream(hand_path, std::ios::binary)
      .write(hand.data(), static_cast<std::streamsize>(hand.size()));
  const ObservableMask back = loadObservable(hand_path);
  CHECK(back.resolution_m == 0.05);
  CHECK(back.cache_key == m.cache_key);
  CHECK(back.num_poses == m.num_poses);
  CHECK(back.cells == m.cells);
  CHECK(back.occupied == m.occupied);
}
