/// @file Catch2 BENCHMARK cases for the mapping module (csqmi and OctoMap side by side), for quick
/// statistics with Catch2's own estimator:
///   bench_mapping_catch --benchmark-samples 20
/// The comparison table with ratios and target checks is bench_mapping; this binary adds
/// Catch2's mean / standard deviation / outlier analysis for the same operations.
#define CATCH_CONFIG_MAIN
#define CATCH_CONFIG_ENABLE_BENCHMARKING
#include <octomap/OcTree.h>

#include <catch2/catch.hpp>
#include <random>
#include <vector>

#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/scan_integrator.hpp"
#include "synthetic_room.hpp"

namespace {

using csqmi::mapping::IntegratorConfig;
using csqmi::mapping::MapConfig;
using csqmi::mapping::OccupancyMap;
using csqmi::mapping::ScanIntegrator;
using csqmi::mapping::VoxelKey;

/// Scan 0 of the synthetic benchmark room, for both libraries.
struct Fixture {
  csqmi::test::SyntheticScan scan = csqmi::test::syntheticRoomScan(0);
  octomap::Pointcloud W_cloud;
  octomap::point3d W_origin;
  Fixture() {
    for (const Eigen::Vector3f& p : scan.S_points) {
      const Eigen::Vector3d w = scan.T_W_S * p.cast<double>();
      W_cloud.push_back(static_cast<float>(w.x()), static_cast<float>(w.y()),
                        static_cast<float>(w.z()));
    }
    const Eigen::Vector3d o = scan.T_W_S.translation();
    W_origin = octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                static_cast<float>(o.z()));
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

}  // namespace

TEST_CASE("insert one 640x480 synthetic scan into a fresh map (0.1 m, 4.5 m)",
          "[mapping][benchmark]") {
  const Fixture& f = fixture();
  IntegratorConfig ic;
  ic.max_range_m = 4.5;
  BENCHMARK_ADVANCED("csqmi default")(Catch::Benchmark::Chronometer meter) {
    OccupancyMap map;
    ScanIntegrator integrator(map, ic);
    meter.measure([&] { return integrator.integrate(f.scan.S_points, f.scan.T_W_S).cells_free; });
  };
  BENCHMARK_ADVANCED("csqmi discretize")(Catch::Benchmark::Chronometer meter) {
    OccupancyMap map;
    IntegratorConfig c = ic;
    c.discretize = true;
    ScanIntegrator integrator(map, c);
    meter.measure([&] { return integrator.integrate(f.scan.S_points, f.scan.T_W_S).cells_free; });
  };
  BENCHMARK_ADVANCED("OctoMap discretize")(Catch::Benchmark::Chronometer meter) {
    octomap::OcTree tree(0.1);
    meter.measure([&] {
      tree.insertPointCloud(f.W_cloud, f.W_origin, 4.5, false, true);
      return tree.size();
    });
  };
  BENCHMARK_ADVANCED("OctoMap default")(Catch::Benchmark::Chronometer meter) {
    octomap::OcTree tree(0.1);
    meter.measure([&] {
      tree.insertPointCloud(f.W_cloud, f.W_origin, 4.5, false, false);
      return tree.size();
    });
  };
}

TEST_CASE("random queries of known cells (synthetic room, 0.03 m)", "[mapping][benchmark]") {
  // The same map in both libraries: 20 scans, discretize, ~1 M known cells.
  MapConfig mc;
  mc.resolution_m = 0.03;
  OccupancyMap map(mc);
  IntegratorConfig ic;
  ic.max_range_m = 4.5;
  ic.discretize = true;
  ScanIntegrator integrator(map, ic);
  octomap::OcTree tree(0.03);
  for (int k = 0; k < 20; ++k) {
    const csqmi::test::SyntheticScan s = csqmi::test::syntheticRoomScan(k);
    integrator.integrate(s.S_points, s.T_W_S);
    octomap::Pointcloud pc;
    for (const Eigen::Vector3f& p : s.S_points) {
      const Eigen::Vector3d w = s.T_W_S * p.cast<double>();
      pc.push_back(static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z()));
    }
    const Eigen::Vector3d o = s.T_W_S.translation();
    tree.insertPointCloud(pc, octomap::point3d(o.x(), o.y(), o.z()), 4.5, false, true);
  }
  std::vector<VoxelKey> known;
  map.forEachKnown([&](const VoxelKey& k, float) { known.push_back(k); });
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<size_t> pick(0, known.size() - 1);
  constexpr size_t kQueries = 1 << 16;
  std::vector<VoxelKey> keys(kQueries);
  std::vector<octomap::OcTreeKey> okeys(kQueries);
  for (size_t i = 0; i < kQueries; ++i) {
    keys[i] = known[pick(rng)];
    okeys[i] = octomap::OcTreeKey(keys[i].x + 32768, keys[i].y + 32768, keys[i].z + 32768);
  }
  BENCHMARK("csqmi probability() x 65536") {
    double sum = 0.0;
    for (const VoxelKey& k : keys) sum += map.probability(k);
    return sum;
  };
  BENCHMARK("OctoMap search() + getOccupancy() x 65536") {
    double sum = 0.0;
    for (const octomap::OcTreeKey& k : okeys) {
      const octomap::OcTreeNode* n = tree.search(k);
      sum += n ? n->getOccupancy() : 0.5;
    }
    return sum;
  };
}
