// Worlds (issue 7, item 1) against independent oracles: a .bt written with liboctomap (its own
// octree answers every cell), voxel PCDs and meshes against the closed-form cells of a box surface
// and dense surface sampling, castRay against a brute-force slab test over every solid cell, the
// traversal against mapping::forEachBeamCell, gap filling and reachability on hand-built rooms.
#include <octomap/OcTree.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/io/pcd.hpp"
#include "csqmi/mapping/ray_traversal.hpp"
#include "csqmi/planning/collision.hpp"
#include "csqmi/sim/world.hpp"
#include "sim_scenes.hpp"
#include "test_support.hpp"

using namespace csqmi;
using namespace csqmi::sim;
using namespace csqmi::sim::test;
using mapping::VoxelKey;

namespace {

std::set<VoxelKey> occupiedSet(const World& w) {
  std::set<VoxelKey> s;
  for (size_t i = 0; i < w.cells().size(); ++i)
    if (w.cells()[i] == static_cast<uint8_t>(Truth::kOccupied))
      s.insert(w.keyOfIndex(static_cast<int64_t>(i)));
  return s;
}

/// The cells whose closed cube meets the surface of the closed box [a, b] (closed form: the cube
/// meets the box and is not inside its interior; a cube is connected).
std::set<VoxelKey> boxSurfaceCells(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  std::set<VoxelKey> s;
  const auto lo = [&](int ax) { return static_cast<int>(std::floor(a[ax] / r)) - 2; };
  const auto hi = [&](int ax) { return static_cast<int>(std::floor(b[ax] / r)) + 2; };
  for (int z = lo(2); z <= hi(2); ++z)
    for (int y = lo(1); y <= hi(1); ++y)
      for (int x = lo(0); x <= hi(0); ++x) {
        const int k[3] = {x, y, z};
        bool meets = true, inside = true;
        for (int ax = 0; ax < 3; ++ax) {
          const double c0 = k[ax] * r, c1 = (k[ax] + 1) * r;
          meets = meets && c0 <= b[ax] && c1 >= a[ax];
          inside = inside && c0 > a[ax] && c1 < b[ax];
        }
        if (meets && !inside) s.emplace(x, y, z);
      }
  return s;
}

/// The 12 triangles of a box (8 corners, outward winding), corners transformed by T.
void boxMesh(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Isometry3d& T,
             std::vector<Eigen::Vector3d>* v, std::vector<std::array<int, 3>>* f) {
  v->clear();
  for (int i = 0; i < 8; ++i)
    v->push_back(
        T * Eigen::Vector3d(i & 1 ? b.x() : a.x(), i & 2 ? b.y() : a.y(), i & 4 ? b.z() : a.z()));
  *f = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
}

void writeObj(const std::string& path, const std::vector<Eigen::Vector3d>& v,
              const std::vector<std::array<int, 3>>& f) {
  std::ofstream o(path);
  o.precision(17);
  for (const auto& p : v) o << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& t : f) o << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
}

void writePly(const std::string& path, const std::vector<Eigen::Vector3d>& v,
              const std::vector<std::array<int, 3>>& f) {
  std::ofstream o(path);
  o.precision(9);
  o << "ply\nformat ascii 1.0\nelement vertex " << v.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << f.size()
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : v) o << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& t : f) o << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
}

void writeBinaryStl(const std::string& path, const std::vector<Eigen::Vector3d>& v,
                    const std::vector<std::array<int, 3>>& f) {
  std::ofstream o(path, std::ios::binary);
  const std::string header = "solid but binary: an 80-byte header may start with 'solid'";
  o << header << std::string(80 - header.size(), ' ');
  const uint32_t n = static_cast<uint32_t>(f.size());
  o.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : f) {
    float rec[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) rec[3 + 3 * k + a] = static_cast<float>(v[t[k]][a]);
    o.write(reinterpret_cast<const char*>(rec), 48);
    o.write("\0\0", 2);
  }
}

void writeStl(const std::string& path, const std::vector<Eigen::Vector3d>& v,
              const std::vector<std::array<int, 3>>& f) {
  std::ofstream o(path);
  o.precision(9);
  o << "solid box\n";
  for (const auto& t : f) {
    const Eigen::Vector3d n = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).normalized();
    o << " facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n  outer loop\n";
    for (int i : t) o << "   vertex " << v[i].x() << " " << v[i].y() << " " << v[i].z() << "\n";
    o << "  endloop\n endfacet\n";
  }
  o << "endsolid box\n";
}

}  // namespace

TEST_CASE("world: a .bt written by liboctomap loads cell for cell", "[world][bt]") {
  // The oracle is liboctomap's own tree: search() answers every cell of the grid.
  const double res = 0.1;
  octomap::OcTree tree(res);
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> coord(-12, 12), zc(-3, 8);
  for (int i = 0; i < 3000; ++i) {
    const octomap::point3d p((coord(rng) + 0.5) * res, (coord(rng) + 0.5) * res,
                             (zc(rng) + 0.5) * res);
    tree.updateNode(p, i % 5 == 0);  // 20% occupied, the rest free; repeated cells keep the last
  }
  tree.toMaxLikelihood();
  tree.prune();
  const std::string path = csqmi::test::makeTempDir("csqmi_sim_bt") + "/w.bt";
  REQUIRE(tree.writeBinary(path));

  const World w = World::fromBt(path, noFill());
  CHECK(w.resolution() == Approx(res));
  CHECK(w.unknownInside());
  size_t known = 0;
  double min_x = 1e9, max_x = -1e9;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    min_x = std::min(min_x, it.getX() - it.getSize() / 2);
    max_x = std::max(max_x, it.getX() + it.getSize() / 2);
  }
  CHECK(w.bounds().min().x() == Approx(min_x));
  CHECK(w.bounds().max().x() == Approx(max_x));
  for (int32_t z = w.minKey().z - 1; z <= w.maxKey().z + 1; ++z)
    for (int32_t y = w.minKey().y - 1; y <= w.maxKey().y + 1; ++y)
      for (int32_t x = w.minKey().x - 1; x <= w.maxKey().x + 1; ++x) {
        const VoxelKey k(x, y, z);
        const Eigen::Vector3d c = mapping::keyToCenter(k, res);
        const octomap::OcTreeNode* n = tree.search(c.x(), c.y(), c.z());
        const Truth expected = n == nullptr
                                   ? Truth::kUnknown
                                   : (tree.isNodeOccupied(n) ? Truth::kOccupied : Truth::kFree);
        REQUIRE(w.truth(k) == expected);
        CHECK(w.isSolid(k) == (expected != Truth::kFree));
        known += expected != Truth::kUnknown;
      }
  CHECK(w.numFree() + w.numOccupied() == known);
  // The truth map for collision checks holds the same states.
  w.map().forEachKnown([&](const VoxelKey& k, float v) {
    const Truth t = v > w.map().logOddsParams().occupied ? Truth::kOccupied : Truth::kFree;
    REQUIRE(t == w.truth(k));
  });
  CHECK(w.map().numKnown() == known);
}

TEST_CASE("world: unknown slivers enclosed by free space are filled, walls are not",
          "[world][fill]") {
  // A free room 20 x 20 x 10 cells with, inside it, (a) an unknown blob 3 x 2 x 2 cells (bounded by
  // free cells on all three axes: filled) and (b) an unknown slab 2 cells thick spanning the whole
  // room in y and z (bounded on x only, by free cells: a wall; kept), and (c) an unknown slab 2
  // thick spanning y and z but only 6 cells long in y (bounded on x and y: filled).
  const double res = 0.1;
  mapping::OccupancyMap m = boxRoomMap(res, VoxelKey(0, 0, 0), VoxelKey(19, 19, 9));
  std::set<VoxelKey> blob, wall, slab;
  for (int z = 4; z <= 5; ++z)
    for (int y = 3; y <= 4; ++y)
      for (int x = 3; x <= 5; ++x) blob.emplace(x, y, z);
  for (int z = 0; z <= 9; ++z)
    for (int y = 0; y <= 19; ++y)
      for (int x = 10; x <= 11; ++x) wall.emplace(x, y, z);
  for (int z = 0; z <= 9; ++z)
    for (int y = 12; y <= 17; ++y)
      for (int x = 15; x <= 16; ++x) slab.emplace(x, y, z);
  for (const auto* s : {&blob, &wall, &slab})
    for (const VoxelKey& k : *s) m.eraseCell(k);

  const World kept = World::fromMap(m, "room", noFill());
  for (const auto* s : {&blob, &wall, &slab})
    for (const VoxelKey& k : *s) CHECK(kept.truth(k) == Truth::kUnknown);
  CHECK(kept.numFilledGaps() == 0);

  MapWorldOptions fill;
  fill.fill_unknown_gaps_m = 0.65;  // runs up to 6 cells
  fill.fill_min_axes = 2;
  const World filled = World::fromMap(m, "room", fill);
  for (const VoxelKey& k : blob) CHECK(filled.truth(k) == Truth::kFree);
  for (const VoxelKey& k : slab) CHECK(filled.truth(k) == Truth::kFree);
  for (const VoxelKey& k : wall) CHECK(filled.truth(k) == Truth::kUnknown);
  CHECK(filled.numFilledGaps() == blob.size() + slab.size());
  // Runs up to 5 cells: the slab's y run (6 cells) no longer counts, so it is bounded on x only
  // (its z run spans the room up to the occupied floor and ceiling): kept.
  fill.fill_unknown_gaps_m = 0.5;
  const World shorter = World::fromMap(m, "room", fill);
  for (const VoxelKey& k : slab) CHECK(shorter.truth(k) == Truth::kUnknown);
  for (const VoxelKey& k : blob) CHECK(shorter.truth(k) == Truth::kFree);
  // One axis suffices: the wall goes too.
  fill.fill_min_axes = 1;
  const World loose = World::fromMap(m, "room", fill);
  for (const VoxelKey& k : wall) CHECK(loose.truth(k) == Truth::kFree);
  // The room's own walls are never filled (occupied on one side, unknown outside).
  for (int y = -1; y <= 20; ++y) CHECK(loose.truth(VoxelKey(-1, y, 3)) == Truth::kOccupied);
  CHECK(loose.truth(VoxelKey(-2, 5, 3)) == Truth::kUnknown);
}

TEST_CASE("world: a voxel PCD marks one cell per point, free inside the grown bounds",
          "[world][pcd]") {
  const double res = 0.2;
  // Cell centres, a duplicate, a point off-centre in the same cell and a NaN point.
  std::vector<Eigen::Vector3f> pts;
  const std::set<VoxelKey> expected{VoxelKey(0, 0, 0), VoxelKey(3, -2, 1), VoxelKey(5, 4, 2)};
  for (const VoxelKey& k : expected) pts.push_back(mapping::keyToCenter(k, res).cast<float>());
  pts.push_back(pts[1]);
  pts.push_back(Eigen::Vector3f(3 * 0.2f + 0.01f, -2 * 0.2f + 0.19f, 0.2f + 0.05f));
  pts.push_back(Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  const std::string path = csqmi::test::makeTempDir("csqmi_sim_pcd") + "/w.pcd";
  io::writePcd(path, pts);
  SurfaceWorldOptions o;
  o.margin_m = 0.5;  // 2.5 cells -> 3 cells
  const World w = World::fromVoxelPcd(path, res, o);
  CHECK_FALSE(w.unknownInside());
  CHECK(occupiedSet(w) == expected);
  CHECK(w.minKey() == VoxelKey(-3, -5, -3));
  CHECK(w.maxKey() == VoxelKey(8, 7, 5));
  CHECK(w.numFree() == static_cast<size_t>(12 * 13 * 9) - expected.size());
  CHECK(w.truth(VoxelKey(-3, -5, -3)) == Truth::kFree);
  CHECK(w.truth(VoxelKey(-4, 0, 0)) == Truth::kUnknown);  // outside the bounds: solid
  CHECK(w.isSolid(VoxelKey(9, 0, 0)));
  // The collision map stores every free cell of the grid (surface worlds).
  CHECK(w.map().numKnown() == static_cast<size_t>(12 * 13 * 9));

  CHECK_THROWS_AS(World::fromVoxelPcd(path, -1.0), InvalidArgument);
  CHECK_THROWS_AS(World::fromVoxelPcd(path + ".missing", res), IoError);
  std::ofstream(path + ".garbage.pcd") << "this is no pcd\n";
  CHECK_THROWS_AS(World::fromVoxelPcd(path + ".garbage.pcd", res), ParseError);
}

TEST_CASE("world: a box mesh voxelises to the cells its surface touches", "[world][mesh]") {
  // Axis-aligned box with faces off the grid planes: the closed-form cell set is exact.
  const double res = 0.1;
  const Eigen::Vector3d a(0.23, 0.31, 0.17), b(1.07, 0.88, 0.64);
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> f;
  boxMesh(a, b, Eigen::Isometry3d::Identity(), &v, &f);
  const std::string dir = csqmi::test::makeTempDir("csqmi_sim_mesh");
  writeObj(dir + "/box.obj", v, f);
  writePly(dir + "/box.ply", v, f);
  writeStl(dir + "/box.stl", v, f);
  writeBinaryStl(dir + "/box_binary.stl", v, f);
  const std::set<VoxelKey> expected = boxSurfaceCells(a, b, res);
  for (const char* name : {"/box.obj", "/box.ply", "/box.stl", "/box_binary.stl"}) {
    INFO(name);
    const World w = World::load(dir + name, res);
    CHECK(occupiedSet(w) == expected);
    CHECK(w.truthAt(0.5 * (a + b)) == Truth::kFree);  // a hollow surface: free inside
  }
  CHECK_THROWS_AS(World::load(dir + "/box.xyz", res), InvalidArgument);
  std::ofstream(dir + "/bad.obj") << "not a mesh at all\n";
  CHECK_THROWS_AS(World::fromMesh(dir + "/bad.obj", res), Error);
  std::ofstream(dir + "/bad.stl") << "not a mesh at all\n";
  CHECK_THROWS_AS(World::fromMesh(dir + "/bad.stl", res), ParseError);
  std::ofstream(dir + "/bad2.stl")
      << "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n";
  CHECK_THROWS_AS(World::fromMesh(dir + "/bad2.stl", res), ParseError);
  CHECK_THROWS_AS(World::fromMesh(dir + "/missing.stl", res), IoError);
}

TEST_CASE("world: a rotated box mesh matches dense sampling of its triangles", "[world][mesh]") {
  const double res = 0.1;
  const Eigen::Vector3d a(-0.4, -0.3, -0.25), b(0.45, 0.35, 0.3);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.013, 0.027, 0.041);
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> f;
  boxMesh(a, b, T, &v, &f);
  const std::string dir = csqmi::test::makeTempDir("csqmi_sim_mesh_rot");
  writeObj(dir + "/box.obj", v, f);
  const World w = World::fromMesh(dir + "/box.obj", res);
  const std::set<VoxelKey> got = occupiedSet(w);
  // Oracle 1: every cell containing a sample of a triangle is occupied.
  // Oracle 2: every occupied cell's centre lies within half a cell diagonal (plus the sampling
  // step) of a sample: a cube touching a triangle cannot be farther.
  const double step = res / 10;
  std::vector<Eigen::Vector3d> samples;
  for (const auto& t : f) {
    const Eigen::Vector3d &p0 = v[t[0]], &p1 = v[t[1]], &p2 = v[t[2]];
    const int n = static_cast<int>(std::ceil(std::max((p1 - p0).norm(), (p2 - p0).norm()) / step));
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
        samples.push_back(p0 + (p1 - p0) * (double(i) / n) + (p2 - p0) * (double(j) / n));
  }
  std::set<VoxelKey> sampled;
  for (const auto& p : samples) {
    VoxelKey k;
    REQUIRE(mapping::coordToKeyChecked(p, 1.0 / res, &k));
    sampled.insert(k);
  }
  for (const VoxelKey& k : sampled) CHECK(got.count(k) == 1);
  const double reach = 0.5 * std::sqrt(3.0) * res + step;
  for (const VoxelKey& k : got) {
    const Eigen::Vector3d c = mapping::keyToCenter(k, res);
    double best = 1e9;
    for (const auto& p : samples) best = std::min(best, (p - c).norm());
    CHECK(best <= reach);
  }
  CHECK(got.size() >= sampled.size());
}

TEST_CASE("world: castRay agrees with a brute-force slab test over every solid cell",
          "[world][ray]") {
  // A random OctoMap-style world: unknown and occupied cells scattered in free space. The oracle
  // intersects the ray with every solid cell of the grid (and the grid's own box, outside of
  // which all is solid) and takes the nearest entry.
  const double res = 0.1;
  mapping::MapConfig mc;
  mc.resolution_m = res;
  mapping::OccupancyMap m(mc);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int z = 0; z < 12; ++z)
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 20; ++x) {
        const double r = u01(rng);
        if (r < 0.04) continue;  // unknown
        m.setLogOdds(VoxelKey(x, y, z), r < 0.08 ? 2.0f : -2.0f);
      }
  const World w = World::fromMap(m, "random", noFill());
  REQUIRE(w.minKey() == VoxelKey(0, 0, 0));
  const Eigen::Vector3d glo(0, 0, 0), ghi(2.0, 1.6, 1.2);
  std::vector<Eigen::Vector3d> solid_lo;
  for (size_t i = 0; i < w.cells().size(); ++i)
    if (w.cells()[i] != 0)
      solid_lo.push_back(mapping::keyToMinCorner(w.keyOfIndex(static_cast<int64_t>(i)), res));
  int hits = 0, misses = 0;
  for (int n = 0; n < 400; ++n) {
    Eigen::Vector3d o(0.05 + 1.9 * u01(rng), 0.05 + 1.5 * u01(rng), 0.05 + 1.1 * u01(rng));
    if (w.truthAt(o) != Truth::kFree) continue;
    const Eigen::Vector3d d =
        Eigen::Vector3d(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5).normalized();
    const double max_range = 0.3 + 2.0 * u01(rng);
    double best = 1e300, t0, t1;
    for (const auto& lo : solid_lo)
      if (slab(o, d, lo, lo + Eigen::Vector3d::Constant(res), &t0, &t1)) best = std::min(best, t0);
    REQUIRE(slab(o, d, glo, ghi, &t0, &t1));
    best = std::min(best, t1);  // leaving the grid: the next cell is unknown, solid
    const std::optional<double> got = w.castRay(o, d, max_range);
    if (best < max_range - 1e-9) {
      REQUIRE(got.has_value());
      CHECK(*got == Approx(best).margin(1e-9));
      ++hits;
    } else if (best > max_range + 1e-9) {
      CHECK_FALSE(got.has_value());
      ++misses;
    }
  }
  CHECK(hits > 100);
  CHECK(misses > 20);
}

TEST_CASE("world: the walk visits mapping::forEachBeamCell's cells bit for bit", "[world][ray]") {
  const World w = World::fromMap(boxRoomMap(0.08, VoxelKey(-20, -15, -5), VoxelKey(25, 18, 12)),
                                 "room", noFill());
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 300; ++n) {
    const Eigen::Vector3d o(1.5 * u(rng), 1.1 * u(rng), 0.3 + 0.4 * u(rng));
    Eigen::Vector3d d(u(rng), u(rng), u(rng));
    if (n % 10 == 0) d.z() = 0.0;  // axis-parallel components too
    if (n % 20 == 0) d.y() = 0.0;
    d.normalize();
    struct Cell {
      VoxelKey k;
      double t0, t1;
    };
    std::vector<Cell> mine, theirs;
    const std::optional<RayHit> h = w.walkRay(o, d, 10.0, [&](int64_t i, double t0, double t1) {
      mine.push_back({w.keyOfIndex(i), t0, t1});
    });
    REQUIRE(h.has_value());  // the room is closed
    bool stopped = false;
    mapping::forEachBeamCell(o, d, 10.0, 0.08, [&](const VoxelKey& k, double t0, double t1) {
      if (w.isSolid(k)) {
        CHECK(k == h->key);
        CHECK(t0 == h->t_enter_m);
        stopped = true;
        return false;
      }
      theirs.push_back({k, t0, t1});
      return true;
    });
    CHECK(stopped);
    REQUIRE(mine.size() == theirs.size());
    for (size_t i = 0; i < mine.size(); ++i) {
      CHECK(mine[i].k == theirs[i].k);
      CHECK(mine[i].t0 == theirs[i].t0);
      CHECK(mine[i].t1 == theirs[i].t1);
    }
  }
}

TEST_CASE("world: a ray towards an unknown cell stops there", "[world][ray][unknown]") {
  // A free corridor along +x at 0.1 m with one unknown cell at x index 7 and an occupied one at 12.
  const double res = 0.1;
  mapping::MapConfig mc;
  mc.resolution_m = res;
  mapping::OccupancyMap m(mc);
  for (int x = 0; x < 20; ++x) m.setLogOdds(VoxelKey(x, 0, 0), x == 12 ? 2.0f : -2.0f);
  m.eraseCell(VoxelKey(7, 0, 0));
  const World w = World::fromMap(m, "corridor", noFill());
  CHECK(w.truth(VoxelKey(7, 0, 0)) == Truth::kUnknown);
  CHECK(w.isSolid(VoxelKey(7, 0, 0)));
  const Eigen::Vector3d o(0.05, 0.05, 0.05), ex(1, 0, 0);
  const std::optional<RayHit> h = w.castRayDetail(o, ex, 4.5);
  REQUIRE(h.has_value());
  CHECK(h->t_enter_m == Approx(0.65));
  CHECK(h->t_exit_m == Approx(0.75));
  CHECK(h->truth == Truth::kUnknown);
  CHECK(h->key == VoxelKey(7, 0, 0));
  // Past it (origin beyond the unknown cell) the occupied cell stops the ray.
  CHECK(*w.castRay(Eigen::Vector3d(0.85, 0.05, 0.05), ex, 4.5) == Approx(0.35));
  CHECK(w.castRayDetail(Eigen::Vector3d(0.85, 0.05, 0.05), ex, 4.5)->truth == Truth::kOccupied);
  // Sideways the ray leaves the one-cell-wide grid at once: outside is solid.
  CHECK(*w.castRay(o, Eigen::Vector3d(0, 1, 0), 4.5) == Approx(0.05));
  // Beyond max range: no hit.
  CHECK_FALSE(w.castRay(o, ex, 0.6).has_value());
  // A solid origin cell: distance 0.
  CHECK(*w.castRay(Eigen::Vector3d(0.72, 0.05, 0.05), ex, 4.5) == 0.0);
  CHECK_THROWS_AS(w.castRay(Eigen::Vector3d(NAN, 0, 0), ex, 1.0), InvalidArgument);
  // A direction of length 2 used to halve every distance (0.175 instead of 0.35), a NaN range
  // to answer "no hit": both are errors naming the argument.
  CHECK_THROWS_WITH(w.castRay(Eigen::Vector3d(0.85, 0.05, 0.05), 2.0 * ex, 4.5),
                    Catch::Contains("dir must be a finite unit vector"));
  CHECK_THROWS_WITH(w.castRay(o, Eigen::Vector3d::Zero(), 4.5),
                    Catch::Contains("dir must be a finite unit vector"));
  CHECK_THROWS_WITH(w.castRayDetail(o, ex, std::nan("")), Catch::Contains("max_range_m is NaN"));
}

TEST_CASE("world: reachable poses keep the largest connected free component", "[world][poses]") {
  // Two free rooms at 0.1 m, 3.0 x 2.0 m and 1.5 x 1.5 m, 1 m high, separated by a 0.2 m wall;
  // a ground robot of radius 0.15 + 0.05 m. The wall is then opened by a door 0.3 m wide (too
  // narrow for a 0.4 m wide robot) and then 0.8 m wide.
  const double res = 0.1;
  const auto build = [&](int door_cells) {
    mapping::MapConfig mc;
    mc.resolution_m = res;
    mapping::OccupancyMap m(mc);
    for (int z = -1; z <= 10; ++z)
      for (int y = -1; y <= 20; ++y)
        for (int x = -1; x <= 47; ++x) {
          const bool big = x >= 0 && x < 30 && y >= 0 && y < 20;
          const bool small = x >= 32 && x < 47 && y >= 0 && y < 15;
          const bool door = (x == 30 || x == 31) && y >= 2 && y < 2 + door_cells;
          const bool free = (big || small || door) && z >= 0 && z < 10;
          m.setLogOdds(VoxelKey(x, y, z), free ? -2.0f : 2.0f);
        }
    return World::fromMap(m, "two rooms", noFill());
  };
  planning::RobotModel robot = planning::RobotModel::ground(0.5);
  robot.body.shape = planning::BodyShape::kCylinder;
  robot.body.radius_m = 0.15;
  robot.body.height_m = 0.8;
  robot.body.clearance_m = 0.1;
  robot.body.margin_m = 0.05;
  robot.mount.R_t_S = Eigen::Vector3d(0, 0, 0.5);
  PoseGridConfig pg;
  pg.spacing_m = 0.1;
  // The body spans z from base + 0.05 to base + 0.85: inside the free 0..1 m.
  const auto cylinderFree = [&](const World& w, const RobotPose& p) {
    // Brute force: every cell whose closed cube meets the inflated cylinder is free.
    const double r = robot.body.radius_m + robot.body.margin_m;
    const double z0 = p.z + robot.body.clearance_m - robot.body.margin_m,
                 z1 = p.z + robot.body.height_m + robot.body.margin_m;
    for (int z = -2; z < 12; ++z)
      for (int y = -3; y < 23; ++y)
        for (int x = -3; x < 50; ++x) {
          if ((z + 1) * res < z0 || z * res > z1) continue;
          const double cx = std::clamp(p.x, x * res, (x + 1) * res);
          const double cy = std::clamp(p.y, y * res, (y + 1) * res);
          if (std::hypot(cx - p.x, cy - p.y) > r - 1e-9) continue;
          if (w.truth(VoxelKey(x, y, z)) != Truth::kFree) return false;
        }
    return true;
  };
  for (int door : {0, 3, 8}) {
    INFO("door cells " << door);
    const World w = build(door);
    const ReachablePoses rp(w, robot, pg);
    // Brute force over the lattice: valid poses, and which room they are in.
    size_t valid_big = 0, valid_small = 0;
    for (int j = -1; j < 21; ++j)
      for (int i = -1; i < 48; ++i) {
        const RobotPose p((i + 0.5) * res, (j + 0.5) * res, 0.0, 0.0);
        if (!cylinderFree(w, p)) continue;
        (p.x < 3.0 ? valid_big : valid_small) += 1;
      }
    // Without a door, disc centres at least 0.2 m from the walls: (3.0 - 0.4) / 0.1 = 26 x 16 in
    // the big room, 11 x 11 in the small one; a door adds poses in front of it and in it.
    if (door == 0) {
      CHECK(valid_big == 26 * 16);
      CHECK(valid_small == 11 * 11);
    }
    CHECK(rp.validPoses().size() == valid_big + valid_small);
    if (door < 8) {
      // 0.3 m is too narrow for the 0.4 m wide robot: the big room is the component.
      CHECK(rp.poses().size() == valid_big);
      CHECK(rp.contains(RobotPose(1.0, 1.0, 0.0, 0.0)));
      CHECK_FALSE(rp.contains(RobotPose(4.0, 0.7, 0.0, 0.0)));
    } else {
      // 0.8 m: the robot passes, both rooms are one component.
      CHECK(rp.poses().size() == valid_big + valid_small);
      CHECK(rp.contains(RobotPose(4.0, 0.7, 0.0, 0.0)));
    }
    for (const RobotPose& p : rp.poses()) REQUIRE(cylinderFree(w, p));
    // The most open pose: the free-start rule by brute force over the component.
    double best = -1;
    RobotPose best_pose;
    for (const RobotPose& p : rp.poses()) {
      int good = 0, total = 0;
      for (int dx = -6; dx <= 6; ++dx)
        for (int dy = -6; dy <= 6; ++dy) {
          ++total;
          good += w.truthAt(Eigen::Vector3d(p.x + dx * res, p.y + dy * res, 0.5)) == Truth::kFree;
        }
      if (double(good) / total > best) {
        best = double(good) / total;
        best_pose = p;
      }
    }
    const std::optional<RobotPose> open = rp.mostOpen(0.6);
    REQUIRE(open.has_value());
    CHECK(open->x == best_pose.x);
    CHECK(open->y == best_pose.y);
    // Seeded starts: start i depends on i alone, is in the component and collision-free.
    for (uint64_t seed = 0; seed < 5; ++seed) {
      const std::optional<RobotPose> s = rp.randomStart(seed), again = rp.randomStart(seed);
      REQUIRE(s.has_value());
      CHECK(s->x == again->x);
      CHECK(s->yaw_rad == again->yaw_rad);
      CHECK(rp.contains(*s));
      CHECK(cylinderFree(w, *s));
    }
    const RobotPose s1 = *rp.randomStart(1), s2 = *rp.randomStart(2);
    CHECK((s1.x != s2.x || s1.y != s2.y));
  }
}

TEST_CASE("world: bad inputs are named", "[world][errors]") {
  mapping::OccupancyMap empty;
  CHECK_THROWS_AS(World::fromMap(empty), InvalidArgument);
  CHECK_THROWS_AS(World::fromOccupiedCells({}, 0.1), InvalidArgument);
  CHECK_THROWS_AS(World::fromOccupiedCells({VoxelKey(0, 0, 0)}, 0.0), InvalidArgument);
  SurfaceWorldOptions huge;
  huge.margin_m = 100.0;
  huge.max_cells = 1000;
  CHECK_THROWS_AS(World::fromOccupiedCells({VoxelKey(0, 0, 0)}, 0.1, huge), OutOfRange);
  MapWorldOptions bad;
  bad.fill_min_axes = 4;
  bad.fill_unknown_gaps_m = -1.0;
  try {
    bad.validate();
    FAIL("no throw");
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    CHECK(what.find("fill_min_axes") != std::string::npos);
    CHECK(what.find("fill_unknown_gaps_m") != std::string::npos);
  }
  CHECK_THROWS_AS(World::fromBt("/nonexistent/w.bt"), IoError);
}
