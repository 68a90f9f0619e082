// OctoMap .bt / .ot import and export against liboctomap (the oracle): exported files are read
// by liboctomap, imported maps are compared with liboctomap's own leaf iteration.
#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>

#include <fcntl.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <random>
#include <sstream>

#include "csqmi/core/error.hpp"
#include "csqmi/io/map_export.hpp"
#include "io_test_support.hpp"

using namespace csqmi;
using namespace csqmi::io;
using namespace csqmi::io::test;
using mapping::CellState;
using mapping::OccupancyMap;
using mapping::VoxelKey;

namespace {
const std::string kData = CSQMI_DATA_DIR;
constexpr int kOffset = 32768;

octomap::OcTreeKey octoKey(const VoxelKey& k) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(k.x + kOffset),
                            static_cast<octomap::key_type>(k.y + kOffset),
                            static_cast<octomap::key_type>(k.z + kOffset));
}

struct FinestCounts {
  uint64_t occupied = 0, free = 0, occupied_leaves = 0;
};

// Cells at the finest resolution covered by the tree's leaves, by liboctomap's own iteration.
FinestCounts countFinest(octomap::OcTree& tree) {
  FinestCounts c;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const uint64_t side = uint64_t{1} << (tree.getTreeDepth() - it.getDepth());
    const uint64_t cells = side * side * side;
    if (tree.isNodeOccupied(*it)) {
      c.occupied += cells;
      ++c.occupied_leaves;
    } else {
      c.free += cells;
    }
  }
  return c;
}

// A small map with negative keys, a prunable all-free 2x2x2 block, a cell exactly at the
// occupancy threshold, and cells at both ends of OctoMap's key range.
OccupancyMap testMap() {
  mapping::MapConfig config;
  config.resolution_m = 0.1;
  OccupancyMap map(config);
  for (int z = -1; z <= 0; ++z) {
    for (int y = -2; y <= 1; ++y) {
      for (int x = -3; x <= 2; ++x) {
        const int r = ((x + y + z) % 3 + 3) % 3;
        if (r == 0) map.setLogOdds({x, y, z}, 1.5f);
        if (r == 1) map.setLogOdds({x, y, z}, -0.8f);
      }
    }
  }
  for (int z = 8; z <= 9; ++z) {
    for (int y = 8; y <= 9; ++y) {
      for (int x = 8; x <= 9; ++x) map.setLogOdds({x, y, z}, -2.0f);
    }
  }
  map.setLogOdds({5, 5, 5}, 0.0f);  // log-odds 0 = p 0.5: free for csqmi (occupied means > 0.5)
  map.setLogOdds({32767, 0, 0}, 3.0f);
  map.setLogOdds({-32768, 1, 0}, -3.0f);
  return map;
}
// Everything written to file descriptor 2 (C stdio, std::cerr, or a library's fprintf) while
// `f` runs, through a temporary file dup2'ed over stderr.
std::string captureStderr(const TempDir& dir, const std::function<void()>& f) {
  const std::string path = dir.file("stderr.txt");
  std::fflush(stderr);
  std::cerr.flush();
  const int saved = ::dup(2);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  REQUIRE(saved >= 0);
  REQUIRE(fd >= 0);
  REQUIRE(::dup2(fd, 2) == 2);
  ::close(fd);
  try {
    f();
  } catch (...) {
    ::dup2(saved, 2);
    ::close(saved);
    throw;
  }
  std::fflush(stderr);
  std::cerr.flush();
  ::dup2(saved, 2);
  ::close(saved);
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  std::remove(path.c_str());
  return text;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST_CASE("exportBt writes nothing to stderr and the same bytes as liboctomap", "[bt][export]") {
  TempDir dir;
  const OccupancyMap map = testMap();
  const std::string path = dir.file("quiet.bt");
  CHECK(captureStderr(dir, [&] { exportBt(map, path); }).empty());
  CHECK(dir.entries() == std::vector<std::string>{"quiet.bt"});
  // The capture sees C stdio and iostream output (what a library would print).
  CHECK(captureStderr(dir, [] {
          std::fputs("stdio ", stderr);
          std::cerr << "iostream";
        }) == "stdio iostream");
  // The oracle for the bytes: liboctomap reads the file and writes the same tree with its own
  // writeBinaryConst (which prints " done." on stderr: Debian builds liboctomap without NDEBUG).
  octomap::OcTree tree(1.0);
  REQUIRE(tree.readBinary(path));
  std::ostringstream octomap_bytes;
  captureStderr(dir, [&] { REQUIRE(tree.writeBinaryConst(octomap_bytes)); });
  CHECK(readAll(path) == octomap_bytes.str());
  // An empty map too (a header without nodes).
  mapping::MapConfig config;
  config.resolution_m = 0.25;
  const std::string empty_path = dir.file("empty.bt");
  CHECK(captureStderr(dir, [&] { exportBt(OccupancyMap(config), empty_path); }).empty());
  octomap::OcTree empty_tree(1.0);
  REQUIRE(empty_tree.readBinary(empty_path));
  std::ostringstream empty_bytes;
  captureStderr(dir, [&] { empty_tree.writeBinaryConst(empty_bytes); });
  CHECK(readAll(empty_path) == empty_bytes.str());
}

TEST_CASE("exportBt: liboctomap reads every known cell with its state", "[bt][export]") {
  TempDir dir;
  const OccupancyMap map = testMap();
  const std::string path = dir.file("map.bt");
  exportBt(map, path);
  CHECK(dir.entries() == std::vector<std::string>{"map.bt"});
  octomap::OcTree tree(1.0);
  REQUIRE(tree.readBinary(path));
  CHECK(tree.getResolution() == 0.1);
  size_t checked = 0;
  map.forEachKnown([&](const VoxelKey& k, float) {
    INFO("cell " << k.x << " " << k.y << " " << k.z);
    // The cells coincide: OctoMap puts our cell centre into key k + 32768.
    const octomap::OcTreeKey ok = tree.coordToKey(octomap::point3d(
        static_cast<float>(map.keyToCenter(k).x()), static_cast<float>(map.keyToCenter(k).y()),
        static_cast<float>(map.keyToCenter(k).z())));
    CHECK(ok == octoKey(k));
    const octomap::OcTreeNode* node = tree.search(octoKey(k));
    REQUIRE(node != nullptr);
    CHECK(tree.isNodeOccupied(node) == map.isOccupied(k));
    ++checked;
  });
  CHECK(checked == map.numKnown());
  CHECK_FALSE(map.isOccupied({5, 5, 5}));
  // Nothing else: the leaves cover exactly the known cells.
  const FinestCounts c = countFinest(tree);
  const mapping::CellCounts mine = map.countCells();
  CHECK(c.occupied == mine.occupied);
  CHECK(c.free == mine.free);
  // The all-free 2x2x2 block was pruned into one leaf one level up, as writeBinary requires.
  bool pruned_block = false;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (it.getDepth() == 15 && it.getIndexKey() == octoKey({8, 8, 8})) {
      pruned_block = !tree.isNodeOccupied(*it);
    }
  }
  CHECK(pruned_block);
}

TEST_CASE("exportBt of an empty map gives an empty tree", "[bt][export]") {
  TempDir dir;
  mapping::MapConfig config;
  config.resolution_m = 0.25;
  const std::string path = dir.file("empty.bt");
  exportBt(OccupancyMap(config), path);
  octomap::OcTree tree(1.0);
  REQUIRE(tree.readBinary(path));
  CHECK(tree.size() == 0);
  CHECK(tree.getResolution() == 0.25);
  const OccupancyMap back = importBt(path);
  CHECK(back.numKnown() == 0);
  CHECK(back.resolution() == 0.25);
}

TEST_CASE("exportBt rejects cells outside OctoMap's key range and leaves no file",
          "[bt][export][errors]") {
  TempDir dir;
  OccupancyMap map = testMap();
  map.setLogOdds({0, 40000, 0}, 1.0f);
  const std::string path = dir.file("far.bt");
  CSQMI_REQUIRE_THROWS_NAMING(exportBt(map, path), OutOfRange, path,
                              "cell (0, 40000, 0) (centre 0.05, 4000.05, 0.05 m) is outside "
                              "OctoMap's 16-bit key range");
  map.eraseCell({0, 40000, 0});
  map.setLogOdds({-32769, 0, 0}, 1.0f);
  REQUIRE_THROWS_AS(exportBt(map, path), OutOfRange);
  CHECK(dir.entries().empty());
  map.eraseCell({-32769, 0, 0});
  const std::string no_dir = dir.file("missing/dir/map.bt");
  CSQMI_REQUIRE_THROWS_NAMING(exportBt(map, no_dir), IoError, no_dir, "cannot open for writing");
  CSQMI_REQUIRE_THROWS_NAMING(exportOccupiedPly(map, no_dir + ".ply"), IoError, no_dir,
                              "cannot open for writing");
  CSQMI_REQUIRE_THROWS_NAMING(exportOccupiedPcd(map, no_dir + ".pcd"), IoError, no_dir,
                              "cannot open for writing");
  CHECK(dir.entries().empty());
}

TEST_CASE("importBt of geb079.bt agrees with liboctomap's leaf iteration", "[bt][import]") {
  const std::string path = kData + "/worlds/geb079.bt";
  octomap::OcTree tree(1.0);
  REQUIRE(tree.readBinary(path));
  const FinestCounts oracle = countFinest(tree);
  CHECK(oracle.occupied_leaves == 143729);  // data/SOURCES.md
  const mapping::OccupancyParams params;
  const OccupancyMap map = importBt(path, params);
  CHECK(map.resolution() == 0.08);
  const mapping::CellCounts mine = map.countCells();
  CHECK(mine.occupied == oracle.occupied);
  CHECK(mine.free == oracle.free);
  const mapping::LogOddsParams lo(params);
  // Spot checks: two opposite corners of every 97th leaf.
  size_t i = 0, checked = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it, ++i) {
    if (i % 97 != 0) continue;
    const octomap::OcTreeKey lo_key = it.getIndexKey();
    const int side = 1 << (tree.getTreeDepth() - it.getDepth());
    const bool occ = tree.isNodeOccupied(*it);
    for (int corner : {0, side - 1}) {
      const VoxelKey k(lo_key[0] + corner - kOffset, lo_key[1] + corner - kOffset,
                       lo_key[2] + corner - kOffset);
      REQUIRE(map.isKnown(k));
      CHECK(map.isOccupied(k) == occ);
      CHECK(*map.logOdds(k) == (occ ? lo.max : lo.min));
      ++checked;
    }
  }
  CHECK(checked > 1000);
  // Unknown space stays unknown: random keys inside the bounding box.
  std::mt19937 rng(3);
  VoxelKey bmin, bmax;
  REQUIRE(map.knownBounds(&bmin, &bmax));
  size_t unknown = 0;
  for (int t = 0; t < 20000; ++t) {
    VoxelKey k;
    for (int a = 0; a < 3; ++a) {
      k[a] = bmin[a] + static_cast<int32_t>(rng() % static_cast<uint32_t>(bmax[a] - bmin[a] + 1));
    }
    const octomap::OcTreeNode* n = tree.search(octoKey(k));
    CHECK((n != nullptr) == map.isKnown(k));
    if (n == nullptr) {
      ++unknown;
    } else {
      CHECK(tree.isNodeOccupied(n) == map.isOccupied(k));
    }
  }
  CHECK(unknown > 1000);  // the map really has unknown regions
}

TEST_CASE("importBt of fr_078_tidyup.bt (0.05 m) and an export round trip", "[bt][import]") {
  TempDir dir;
  const std::string path = kData + "/worlds/fr_078_tidyup.bt";
  octomap::OcTree tree(1.0);
  REQUIRE(tree.readBinary(path));
  const FinestCounts oracle = countFinest(tree);
  CHECK(oracle.occupied_leaves == 234303);
  const OccupancyMap map = importBt(path);
  CHECK(map.resolution() == 0.05);
  CHECK(map.countCells().occupied == oracle.occupied);
  CHECK(map.countCells().free == oracle.free);
  // Export again and let liboctomap count: the same cells in the same states.
  const std::string out = dir.file("again.bt");
  exportBt(map, out);
  octomap::OcTree back(1.0);
  REQUIRE(back.readBinary(out));
  const FinestCounts again = countFinest(back);
  CHECK(again.occupied == oracle.occupied);
  CHECK(again.free == oracle.free);
  CHECK(back.getResolution() == 0.05);
}

TEST_CASE("importBt of a .ot keeps each node's stored log-odds", "[bt][import]") {
  TempDir dir;
  octomap::OcTree tree(0.2);
  for (int i = 0; i < 3; ++i) {
    tree.updateNode(octomap::point3d(0.1f, 0.1f, 0.1f), true);
    tree.updateNode(octomap::point3d(-1.1f, 0.5f, 2.3f), i % 2 == 0);
  }
  tree.updateNode(octomap::point3d(-0.3f, -0.3f, 0.1f), false);
  for (int x = 0; x < 4; ++x) {  // an aligned 4x4x4 free block that prunes into one leaf
    for (int y = 0; y < 4; ++y) {
      for (int z = 0; z < 4; ++z) {
        tree.updateNode(octomap::point3d(4.1f + 0.2f * x, 4.1f + 0.2f * y, 4.1f + 0.2f * z), false);
      }
    }
  }
  tree.prune();
  const std::string path = dir.file("tree.ot");
  REQUIRE(tree.write(path));
  const OccupancyMap map = importBt(path);
  CHECK(map.resolution() == Approx(0.2));
  uint64_t cells = 0;
  bool saw_pruned = false;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey base = it.getIndexKey();
    const int side = 1 << (tree.getTreeDepth() - it.getDepth());
    saw_pruned |= side > 1;
    for (int dz = 0; dz < side; ++dz) {
      for (int dy = 0; dy < side; ++dy) {
        for (int dx = 0; dx < side; ++dx) {
          const VoxelKey k(base[0] + dx - kOffset, base[1] + dy - kOffset, base[2] + dz - kOffset);
          REQUIRE(map.isKnown(k));
          CHECK(*map.logOdds(k) == it->getLogOdds());
          ++cells;
        }
      }
    }
  }
  CHECK(saw_pruned);
  CHECK(cells == map.numKnown());
}

TEST_CASE("importBt reports malformed files and never crashes", "[bt][import][errors]") {
  TempDir dir;
  const std::string path = dir.file("bad.bt");
  const std::string header =
      "# Octomap OcTree binary file\n# comment\nid OcTree\nsize 9\nres 0.1\ndata\n";
  SECTION("missing file") {
    CSQMI_REQUIRE_THROWS_NAMING((void)importBt(path), IoError, path, "no such file");
  }
  SECTION("not an OctoMap file") {
    writeFile(path, "VERSION 0.7\nFIELDS x y z\n");
    CSQMI_REQUIRE_THROWS_NAMING((void)importBt(path), ParseError, path + ":1",
                                "not an OctoMap file");
  }
  SECTION("header problems") {
    writeFile(path, "# Octomap OcTree binary file\nid OcTree\nsize 1\nresolution 0.1\ndata\n");
    CSQMI_REQUIRE_THROWS_NAMING((void)importBt(path), ParseError, path + ":4",
                                "unknown header keyword 'resolution'");
    writeFile(path, "# Octomap OcTree binary file\nid OcTree\nsize 1\ndata\n");
    CSQMI_REQUIRE_THROWS_NAMING((void)importBt(path), ParseError, path, "no 'res' line");
    writeFile(path, "# Octomap OcTree binary file\nid OcTree\nsize 1\nres -0.1\ndata\n");
    CSQMI_REQUIRE_THROWS_NAMING((void)importBt(path), ParseError, path + ":4",
                                "res '-0.1' is not a positive finite number");
    writeFile(path, "# Octomap OcTree binary file\nid OcTree\nsize 1\nres 0.1\n");
    CSQMI_REQUIRE_THROWS_NAMING((void)importBt(path), ParseError, path,
                                "truncated header: the file ends without a 'data' line");
    writeFile(path, "# Octomap OcTree file\nid ColorOcTree\nsize 1\nres 0.1\ndata\n");
    CSQMI_REQUIRE_THROWS_NAMING((void)importBt(path), ParseError, path,
                                "unsupported tree type 'ColorOcTree'");
  }
  SECTION("truncated tree data") {
    const std::string good = readFile(kData + "/worlds/geb079.bt");
    writeFile(path, good.substr(0, good.size() / 2));
    CSQMI_REQUIRE_THROWS_NAMING((void)importBt(path), ParseError, path, "truncated tree data");
  }
  SECTION("node count differs from the header") {
    std::string s = header;
    s.replace(s.find("size 9"), 6, "size 10");
    writeFile(path, s + std::string("\x55\x55", 2));
    CSQMI_REQUIRE_THROWS_NAMING((void)importBt(path), ParseError, path,
                                "the header declares 10 nodes, the tree data holds 9");
  }
  SECTION("a tree that would expand to too many cells") {
    // Root with eight free children at depth 1: 8 * 2^45 cells.
    writeFile(path, header + std::string("\x55\x55", 2));
    CSQMI_REQUIRE_THROWS_NAMING((void)importBt(path), OutOfRange, path,
                                "expands to more than 268435456 cells");
  }
  SECTION("a tree deeper than 16 levels") {
    std::string s = header;
    s.replace(s.find("size 9"), 6, "size 999");
    writeFile(path, s + std::string(64, '\xFF'));
    CSQMI_REQUIRE_THROWS_NAMING((void)importBt(path), ParseError, path,
                                "a node at depth 16 has children");
  }
  SECTION("random corruption of an exported map") {
    const std::string good_path = dir.file("good.bt");
    exportBt(testMap(), good_path);
    const std::string good = readFile(good_path);
    std::mt19937 rng(11);
    size_t errors = 0;
    for (int trial = 0; trial < 200; ++trial) {
      std::string s = good;
      if (trial % 2 == 0) {
        s.resize(rng() % s.size());
      } else {
        for (int k = 0; k < 2; ++k) s[rng() % s.size()] = static_cast<char>(rng());
      }
      writeFile(path, s);
      try {
        (void)importBt(path, {}, uint64_t{1} << 22);
      } catch (const csqmi::Error& e) {
        CHECK_THAT(e.what(), Catch::Contains(path));
        ++errors;
      }
    }
    CHECK(errors > 50);
  }
}
