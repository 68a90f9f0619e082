// Edges of the information API (issue 10, item 6): sensors with no beams or no range, NaN
// occupancies, empty beams and actions, zero directions, huge ranges and sizes. Every answer is a
// hand-worked value or a csqmi::Error naming the argument (docs/api_edges.md).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/information/action_information.hpp"
#include "csqmi/information/beam_caster.hpp"
#include "csqmi/information/beam_csqmi.hpp"
#include "csqmi/information/beam_mi.hpp"
#include "csqmi/information/reward_surface.hpp"
#include "csqmi/information/sensor_model.hpp"
#include "csqmi/mapping/occupancy_map.hpp"

using namespace csqmi;
using namespace csqmi::information;
using Catch::Matchers::Contains;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

SensorModel oneBeam(double z_max_m) {
  SensorModel s;
  s.name = "one";
  s.S_directions = {Eigen::Vector3d::UnitX()};
  s.beam.z_max_m = z_max_m;
  return s;
}
}  // namespace

TEST_CASE("sensor models with no beams, no range or bad grids are rejected by name",
          "[information][edges]") {
  SensorModel none;
  CHECK_THROWS_WITH(none.validate(), Contains("S_directions must hold at least one beam"));
  CHECK_THROWS_WITH(ActionEvaluator(none), Contains("S_directions"));
  SensorModel zero_range = oneBeam(0.0);
  CHECK_THROWS_WITH(ActionEvaluator(zero_range), Contains("z_max_m"));
  SensorModel zero_dir = oneBeam(4.5);
  zero_dir.S_directions[0].setZero();
  CHECK_THROWS_WITH(zero_dir.validate(), Contains("S_directions[0] must be a finite unit vector"));
  BeamParams b;
  b.sigma_m = 0.0;
  CHECK_THROWS_WITH(b.validate(), Contains("sigma_m"));
  b = BeamParams{};
  b.z_min_m = kNaN;
  CHECK_THROWS_WITH(b.validate(), Contains("z_min_m"));
  SphericalGridConfig g;
  g.horizontal_beams = 0;
  CHECK_THROWS_WITH(SensorModel::fromSphericalGrid(g, BeamParams{}), Contains("horizontal_beams"));
  g = SphericalGridConfig{};
  g.vertical_fov_deg = kNaN;
  CHECK_THROWS_WITH(g.validate(), Contains("vertical_fov_deg"));
  // 10^10 beams (240 GB of directions) used to end in std::bad_alloc / length_error, not a
  // csqmi::Error.
  g = SphericalGridConfig{};
  g.horizontal_beams = 100000;
  g.vertical_beams = 100000;
  CHECK_THROWS_WITH(g.validate(), Contains("horizontal_beams * vertical_beams"));
  CHECK_THROWS_WITH(SensorModel::preset("kinect"), Contains("unknown sensor preset 'kinect'"));
}

TEST_CASE("empty beams carry no information, bad cells are named", "[information][edges]") {
  const BeamParams p;
  // No cell: the only event is "no hit" with probability 1, so z is known: I = 0 exactly.
  CHECK(beamCsqmi(std::vector<BeamSample>{}, p) == 0.0);
  CHECK(beamMi(std::vector<BeamSample>{}, p) == 0.0);
  CHECK(beamFsmi(std::vector<BeamSample>{}, p) == 0.0);
  const std::vector<BeamSample> nan_occ = {{1.0, 0.5}, {1.1, kNaN}};
  CHECK_THROWS_WITH(beamCsqmi(nan_occ, p), Contains("beam cell 1: occupancy"));
  CHECK_THROWS_WITH(beamMi(nan_occ, p), Contains("beam cell 1: occupancy"));
  CHECK_THROWS_WITH(beamFsmi(nan_occ, p), Contains("beam cell 1: occupancy"));
  const std::vector<BeamSample> nan_range = {{kNaN, 0.5}};
  CHECK_THROWS_WITH(beamEvents(nan_range, p), Contains("range_m is not finite"));
  const std::vector<BeamSample> over = {{1.0, 1.5}};
  CHECK_THROWS_WITH(beamCsqmi(over, p), Contains("occupancy must lie in [0, 1]"));
  // A known-free beam (every o = 0) says nothing either: the reading is z_max for sure.
  const std::vector<BeamSample> free_cells = {{1.0, 0.0}, {1.1, 0.0}};
  CHECK(beamCsqmi(free_cells, p) == Approx(0.0).margin(1e-12));
  CsqmiOptions o;
  o.beta = 0.0;
  CHECK_THROWS_WITH(o.validate(), Contains("beta"));
  MiOptions mi;
  mi.nodes_per_sigma = kNaN;
  CHECK_THROWS_WITH(mi.validate(), Contains("nodes_per_sigma"));
  // 1e12 nodes per sigma: the quadrature would take ~1e14 nodes (hours) for one beam.
  mi.nodes_per_sigma = 1e12;
  CHECK_THROWS_WITH(mi.validate(), Contains("nodes_per_sigma"));
}

TEST_CASE("Alg. 1 on empty inputs and bad gammas", "[information][edges]") {
  CHECK_THROWS_WITH(GreedyBeamSelector(kNaN), Contains("gamma"));
  CHECK_THROWS_WITH(GreedyBeamSelector(1.5), Contains("gamma"));
  const ActionResult r = greedyBeamInformation({}, BeamParams{});
  CHECK(r.nats == 0.0);
  CHECK(r.beams_total == 0);
  KeyedBeam mismatch;
  mismatch.keys = {1, 2};
  mismatch.cells = {{1.0, 0.5}};
  CHECK_THROWS_WITH(greedyBeamInformation({mismatch}, BeamParams{}),
                    Contains("beam 0 has 2 keys but 1 cells"));
  // 2^64 - 1 marks the AnyHit table's empty slots: as a cell id it corrupted the table.
  KeyedBeam reserved;
  reserved.keys = {7, ~uint64_t{0}};
  reserved.cells = {{1.0, 0.5}, {1.1, 0.5}};
  CHECK_THROWS_WITH(greedyBeamInformation({reserved}, BeamParams{}),
                    Contains("beam 0 key 1 is 2^64 - 1"));
  AnyHitMap any;
  CHECK_THROWS_WITH(any.add(~uint64_t{0}, 0.5), Contains("reserved"));
  CHECK(any.get(~uint64_t{0}) == 0.0);
  any.add(3, 0.25);
  any.add(3, 0.5);
  CHECK(any.get(3) == 0.75);
  CHECK(any.size() == 1);
  ActionConfig c;
  c.gamma = kNaN;
  CHECK_THROWS_WITH(ActionEvaluator(SensorModel::rgbd(), c), Contains("gamma"));
  // An action with no pose: no beam, no information.
  const mapping::OccupancyMap map;
  const ActionEvaluator ev(SensorModel::rgbd());
  const ActionResult e = ev.evaluate(map, {});
  CHECK(e.nats == 0.0);
  CHECK(e.beams_total == 0);
  CHECK(e.cells_traversed == 0);
}

TEST_CASE("evaluatePose names a sensor outside the key range", "[information][edges]") {
  const mapping::OccupancyMap map;
  const ActionEvaluator ev(SensorModel::rgbd());
  Pose far = Pose::Identity();
  far.translation().x() = 1e6;
  CHECK_THROWS_WITH(ev.evaluatePose(map, SensorPose(far)),
                    Contains("sensor pose 0") && Contains("outside the map's key range"));
  CHECK_THROWS_WITH(ev.evaluate(map, {SensorPose(), SensorPose(far)}), Contains("sensor pose 1"));
}

TEST_CASE("a huge z_max walks to where the pass probability underflows", "[information][edges]") {
  // Every cell unknown (o = 0.5): after n cells the pass probability is 2^-n, which rounds to 0
  // at n = 1075 (2^-1074 is the smallest double), where the walk stops. z_max = 1e300 used to size
  // the beam scratch as size_t(3e300 / res): undefined behaviour (UBSan float-cast-overflow).
  mapping::MapConfig mc;
  mc.resolution_m = 1.0;
  const mapping::OccupancyMap map(mc);
  ActionConfig c;
  c.record_used_beams = false;
  const ActionEvaluator ev(oneBeam(1e300), c);
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(0.5, 0.5, 0.5);  // a cell centre: the beam follows +x
  const ActionResult r = ev.evaluatePose(map, SensorPose(T));
  CHECK(r.beams_total == 1);
  CHECK(r.beams_used == 1);
  CHECK(r.cells_traversed == 1075);  // the sensor's own cell is skipped
  CHECK(std::isfinite(r.nats));
  CHECK(r.nats > 0.0);
}

TEST_CASE("castBeamCells names zero directions and bad origins", "[information][edges]") {
  mapping::OccupancyMap map;
  mapping::OccupancyMap::ConstAccessor acc(map);
  CastBeam out;
  const Eigen::Vector3d o(0.05, 0.05, 0.05);
  CHECK_THROWS_WITH(castBeamCells(map, acc, o, Eigen::Vector3d::Zero(), 4.5, &out),
                    Contains("W_dir"));
  CHECK_THROWS_WITH(
      castBeamCells(map, acc, Eigen::Vector3d(kNaN, 0, 0), Eigen::Vector3d::UnitX(), 4.5, &out),
      Contains("W_origin"));
  CHECK_THROWS_AS(
      castBeamCells(map, acc, Eigen::Vector3d(1e6, 0, 0), Eigen::Vector3d::UnitX(), 4.5, &out),
      OutOfRange);
  CHECK_THROWS_WITH(castBeamCells(map, acc, o, Eigen::Vector3d::UnitX(), kNaN, &out),
                    Contains("z_max_m"));
  // Hand-worked: along +x from a cell centre up to 0.3 m: cells 0..3, entered at 0, 0.05, 0.15
  // and 0.25 (all below 0.3; the last one's exit capped at 0.3), unknown (0.5), each range the
  // midpoint of its chord.
  CHECK(castBeamCells(map, acc, o, Eigen::Vector3d::UnitX(), 0.3, &out) == 4);
  CHECK(out.cells[0].range_m == Approx(0.025));
  CHECK(out.cells[1].range_m == Approx(0.1));
  CHECK(out.cells[3].range_m == Approx(0.275));
  CHECK(out.cells[2].occupancy == 0.5);
  CHECK(castBeamCells(map, acc, o, Eigen::Vector3d::UnitX(), 0.0, &out) == 0);
}

TEST_CASE("computeRewardSurface refuses an empty map and bad requests", "[information][edges]") {
  const mapping::OccupancyMap map;
  SurfaceRequest req;
  CHECK_THROWS_WITH(computeRewardSurface(map, SensorModel::laser2dOmni(8), req),
                    Contains("known cell"));
  // Two known cells 2 km apart at 0.1 m: 20001 x 20001 = 4e8 surface cells, 3.2 GB per surface
  // (cells at the key range's extremes: 4e12, std::bad_alloc).
  mapping::OccupancyMap wide;
  wide.setLogOdds(mapping::VoxelKey(0, 0, 5), -2.0f);
  wide.setLogOdds(mapping::VoxelKey(20000, 20000, 5), -2.0f);
  CHECK_THROWS_WITH(computeRewardSurface(wide, SensorModel::laser2dOmni(8), req),
                    Contains("20001 x 20001") && Contains("stride"));
  req.height_m = 1e9;  // a slice outside the key range
  CHECK_THROWS_AS(computeRewardSurface(wide, SensorModel::laser2dOmni(8), req), OutOfRange);
  req = SurfaceRequest{};
  req.stride = 0;
  CHECK_THROWS_WITH(req.validate(), Contains("stride"));
  req = SurfaceRequest{};
  req.threads = 100000;  // OpenMP crashes when asked for that many threads
  CHECK_THROWS_WITH(req.validate(), Contains("threads"));
  req = SurfaceRequest{};
  req.height_m = kNaN;
  CHECK_THROWS_WITH(req.validate(), Contains("height_m"));
}
