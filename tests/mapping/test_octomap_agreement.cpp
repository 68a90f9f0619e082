/// Agreement of csqmi's ScanIntegrator + OccupancyMap with liboctomap's
/// OcTree::insertPointCloud(scan, origin, maxrange, lazy_eval = false, discretize), the oracle,
/// on real RGB-D frames (data/sequences/*/pcd_stride2, office1.pcd) and on the synthetic
/// synthetic benchmark room. Both maps use the same resolution and OctoMap's default occupancy
/// parameters (csqmi's defaults are the same: hit 0.7, miss 0.4, clamp 0.1192 / 0.971).
///
/// Where the two may differ (they are not bit-identical by construction):
///  1. OctoMap's point3d is float. The world cloud handed to OctoMap is csqmi's own double
///     transform rounded to float (~0.2 um at 4 m), so an endpoint within float epsilon of a cell
///     border can fall in the neighbouring cell. The ray direction is float and normalised with a
///     float length in computeRayKeys, so two border crossings that are (nearly) tied may be taken
///     in the other order; csqmi uses the un-normalised double direction. Tie-breaking on exact
///     ties is the same in both (x before y before z only when strictly smaller).
///  2. computeRayKeys stops early when the distance travelled exceeds the (float) ray length
///     before the end key is reached (accumulated rounding), so it can leave out the last free
///     cells before the endpoint; csqmi takes exactly |dx| + |dy| + |dz| - 1 steps.
///  3. With a max range, OctoMap decides "is a max-range ray" with a float norm and builds the
///     truncated end point in float (origin + direction * (float)maxrange); csqmi does both in
///     double, so a ray whose length is within float epsilon of max range can be a hit in one and
///     a pass-through in the other.
///  4. With discretize, OctoMap's cell centres are rounded to float (keyToCoord), csqmi's are
///     double.
///  5. OctoMap calls a cell occupied when log-odds >= threshold, csqmi when > threshold; the two
///     differ only for a log-odds of exactly 0 (a sum of float hit and miss updates that is
///     practically never exactly 0; counted anyway below).
/// What was measured (x86-64, g++ 12): on the two RGB-D sequences the maps are identical but for
/// at most one cell in 4 * 10^5 (case 1: slambook2 frame 1 has a point at world y = -2.500000005,
/// which float rounds to -2.5, so at 0.05 m it ends in cell -51 in csqmi and -50 in OctoMap); the
/// differences concentrate where the sensor origin lies exactly
/// on cell borders (office1.pcd's VIEWPOINT is (0, 0, 0), the synthetic room's origins have y = 0
/// and z = 0.2), because rays from there pass exactly through cell edges (true ties, broken by
/// each library's own rounding, cases 1 and 4); move the sensor off the borders and the synthetic
/// maps are identical cell for cell. A differing common cell differs by one miss (0.405) or by a
/// hit against a miss (1.253): per scan each cell changes at most once, hit wins, in both.
#include <octomap/OcTree.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include "synthetic_room.hpp"

#include "csqmi/io/pcd.hpp"
#include "csqmi/io/sequence.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/scan_integrator.hpp"

namespace {

using csqmi::Pose;
using csqmi::mapping::CellState;
using csqmi::mapping::IntegratorConfig;
using csqmi::mapping::MapConfig;
using csqmi::mapping::OccupancyMap;
using csqmi::mapping::ScanIntegrator;
using csqmi::mapping::VoxelKey;

/// csqmi cell index = floor(coord / res) = OctoMap key - 32768 (OctoMap's tree_max_val).
constexpr int kOctoKeyOffset = 32768;

struct TestScan {
  std::vector<Eigen::Vector3f> S_points;  ///< sensor frame (NaNs possible)
  Pose T_W_S = Pose::Identity();
};

/// The synthetic benchmark room (tests/support/synthetic_room.hpp), as a TestScan.
TestScan syntheticRoomScan(int k, const Eigen::Vector3d& origin_offset = Eigen::Vector3d::Zero()) {
  csqmi::test::SyntheticScan sc = csqmi::test::syntheticRoomScan(k, origin_offset);
  return TestScan{std::move(sc.S_points), sc.T_W_S};
}

std::vector<TestScan> loadSequence(const std::string& dir) {
  auto src = csqmi::io::openSequence({dir});
  std::vector<TestScan> out;
  for (size_t i = 0; i < src->size(); ++i) {
    csqmi::io::Frame f = src->frame(i);
    out.push_back({std::move(f.S_points), f.T_W_S});
  }
  return out;
}

/// Finite points of a scan in the world frame, as OctoMap takes them: csqmi's double transform
/// rounded to float.
octomap::Pointcloud worldCloud(const TestScan& s) {
  octomap::Pointcloud pc;
  pc.reserve(s.S_points.size());
  for (const Eigen::Vector3f& p : s.S_points) {
    if (!p.allFinite()) continue;  // OctoMap has no NaN guard: filter as any caller must
    const Eigen::Vector3d w = s.T_W_S * p.cast<double>();
    pc.push_back(static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z()));
  }
  return pc;
}

struct Agreement {
  size_t csqmi_known = 0, octomap_known = 0;  // OctoMap: leafs expanded to the finest depth
  size_t common = 0, only_csqmi = 0, only_octomap = 0;
  size_t state_disagree = 0, logodds_disagree = 0;
  float max_logodds_diff = 0.0f;
  [[nodiscard]] double stateAgreement() const {
    return common ? 1.0 - static_cast<double>(state_disagree) / common : 0.0;
  }
  [[nodiscard]] double knownJaccard() const {
    const size_t uni = common + only_csqmi + only_octomap;
    return uni ? static_cast<double>(common) / uni : 1.0;
  }
  [[nodiscard]] double logOddsAgreement() const {
    return common ? 1.0 - static_cast<double>(logodds_disagree) / common : 0.0;
  }
};

/// Compares every known cell at the finest depth. A pruned OctoMap leaf at depth d < 16 stands
/// for 8^(16 - d) cells with its value: expanded here.
Agreement compareMaps(const OccupancyMap& map, const octomap::OcTree& tree) {
  const unsigned max_depth = tree.getTreeDepth();
  std::unordered_map<uint64_t, float> octo;
  octo.reserve(map.numKnown() * 2);
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey lo = it.getIndexKey();  // lower corner of the (maybe pruned) leaf
    const int span = 1 << (max_depth - it.getDepth());
    const float v = it->getLogOdds();
    for (int dz = 0; dz < span; ++dz) {
      for (int dy = 0; dy < span; ++dy) {
        for (int dx = 0; dx < span; ++dx) {
          const VoxelKey k(lo[0] + dx - kOctoKeyOffset, lo[1] + dy - kOctoKeyOffset,
                           lo[2] + dz - kOctoKeyOffset);
          octo.emplace(csqmi::mapping::packKey(k), v);
        }
      }
    }
  }
  Agreement a;
  a.csqmi_known = map.numKnown();
  a.octomap_known = octo.size();
  const float octo_thr = tree.getOccupancyThresLog();
  map.forEachKnown([&](const VoxelKey& k, float v) {
    const auto it = octo.find(csqmi::mapping::packKey(k));
    if (it == octo.end()) {
      ++a.only_csqmi;
      return;
    }
    ++a.common;
    const bool csqmi_occ = map.stateOfLogOdds(v) == CellState::kOccupied;
    const bool octo_occ = it->second >= octo_thr;  // OcTree::isNodeOccupied
    if (csqmi_occ != octo_occ) ++a.state_disagree;
    const float diff = std::abs(v - it->second);
    a.max_logodds_diff = std::max(a.max_logodds_diff, diff);
    if (!(diff <= 1e-4f)) ++a.logodds_disagree;
  });
  a.only_octomap = a.octomap_known - a.common;
  return a;
}

/// Integrates `scans` into a csqmi map and an OcTree with the same settings and compares them.
Agreement runBoth(const std::vector<TestScan>& scans, double resolution_m, double max_range_m,
                  bool discretize) {
  MapConfig mc;
  mc.resolution_m = resolution_m;
  OccupancyMap map(mc);
  IntegratorConfig ic;
  ic.max_range_m = max_range_m;
  ic.discretize = discretize;
  ScanIntegrator integrator(map, ic);
  octomap::OcTree tree(resolution_m);  // default occupancy parameters
  for (const TestScan& s : scans) {
    integrator.integrate(s.S_points, s.T_W_S);
    const Eigen::Vector3d o = s.T_W_S.translation();
    tree.insertPointCloud(worldCloud(s),
                          octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                           static_cast<float>(o.z())),
                          max_range_m, /*lazy_eval=*/false, discretize);
  }
  return compareMaps(map, tree);
}

void report(const std::string& scene, double res, double max_range, bool discretize,
            const Agreement& a) {
  std::cout << "[octomap agreement] " << scene << " res " << res << " max_range " << max_range
            << (discretize ? " discretize" : " default") << ": known csqmi " << a.csqmi_known
            << ", OctoMap " << a.octomap_known << ", common " << a.common << ", only csqmi "
            << a.only_csqmi << ", only OctoMap " << a.only_octomap << ", state disagree "
            << a.state_disagree << ", log-odds disagree " << a.logodds_disagree << " (max |diff| "
            << a.max_logodds_diff << "); jaccard " << a.knownJaccard() << ", state "
            << a.stateAgreement() << "\n";
}

/// Thresholds of the agreement test (fractions).
struct Tolerance {
  double state = 0.999;     ///< cells known in both with the same state
  double jaccard = 0.995;   ///< |A and B| / |A or B| of the known sets
  double log_odds = 0.999;  ///< common cells with |log-odds difference| <= 1e-4
};

void checkAgreement(const std::string& scene, const std::vector<TestScan>& scans,
                    const Tolerance& tol = Tolerance()) {
  const double res = GENERATE(0.1, 0.05);
  const double max_range = GENERATE(4.5, -1.0);
  const bool discretize = GENERATE(false, true);
  CAPTURE(scene, res, max_range, discretize);
  const Agreement a = runBoth(scans, res, max_range, discretize);
  report(scene, res, max_range, discretize, a);
  CAPTURE(a.csqmi_known, a.octomap_known, a.common, a.only_csqmi, a.only_octomap, a.state_disagree,
          a.logodds_disagree);
  REQUIRE(a.common > 1000);
  CHECK(a.stateAgreement() >= tol.state);
  CHECK(a.knownJaccard() >= tol.jaccard);
  CHECK(a.logOddsAgreement() >= tol.log_odds);
}

const std::string kData = CSQMI_DATA_DIR;

}  // namespace

TEST_CASE("OctoMap agreement: slambook2 living room frames", "[mapping][octomap]") {
  static const std::vector<TestScan> scans =
      loadSequence(kData + "/sequences/slambook2_living_room/pcd_stride2");
  REQUIRE(scans.size() == 5);
  checkAgreement("slambook2_living_room", scans);
}

TEST_CASE("OctoMap agreement: sun3d study room frames", "[mapping][octomap]") {
  static const std::vector<TestScan> scans =
      loadSequence(kData + "/sequences/sun3d_studyroom/pcd_stride2");
  REQUIRE(scans.size() == 5);
  checkAgreement("sun3d_studyroom", scans);
}

TEST_CASE("OctoMap agreement: office1.pcd, organized 640x480 with NaNs", "[mapping][octomap]") {
  static const std::vector<TestScan> scans = [] {
    csqmi::io::PcdCloud c = csqmi::io::readPcd(kData + "/fixtures/pcl/office1.pcd");
    return std::vector<TestScan>{{std::move(c.points), c.T_W_S}};
  }();
  REQUIRE(scans.front().S_points.size() == 640u * 480u);
  checkAgreement("office1", scans);
}

TEST_CASE("OctoMap agreement: synthetic benchmark room", "[mapping][octomap]") {
  // The synthetic room scene exactly. Its sensor origins lie on cell borders (y = 0, z = 0.2, and
  // x = 0.02 k for k = 0, 5, 10, 15), and with discretize every ray ends at a cell centre, so rays
  // pass exactly through cell edges and corners: genuine ties in the traversal, which each
  // library then breaks by its own rounding (OctoMap's float origin, direction and cell centres,
  // csqmi's double). Measured here: up to 0.2% of common cells differ by one miss in that case
  // (0.1 m, discretize), no state disagreement, known sets >= 99.8% alike. The
  // log-odds threshold is 99.5% for this scene; the off-grid variant below holds 99.9% (it is in
  // fact identical cell for cell on x86-64), which locates every difference at those ties.
  // Four of the benchmark's 20 scans keep OctoMap's default mode (~0.2-0.5 s a scan) affordable.
  static const std::vector<TestScan> scans = {syntheticRoomScan(0), syntheticRoomScan(6),
                                              syntheticRoomScan(13), syntheticRoomScan(19)};
  Tolerance tol;
  tol.log_odds = 0.995;
  checkAgreement("synthetic_room", scans, tol);
}

TEST_CASE("OctoMap agreement: synthetic room, sensor off the cell borders", "[mapping][octomap]") {
  const Eigen::Vector3d offset(0.0123, 0.0071, 0.0033);
  static const std::vector<TestScan> scans = {
      syntheticRoomScan(0, offset), syntheticRoomScan(6, offset), syntheticRoomScan(13, offset),
      syntheticRoomScan(19, offset)};
  checkAgreement("synthetic_room_offgrid", scans);
}
