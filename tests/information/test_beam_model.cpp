// Sensor models and the event indexing of the beam model (Charrow et al. 2015, eq. (6)-(7)).
#include <catch2/catch.hpp>
#include <cmath>

#include "csqmi/core/error.hpp"
#include "csqmi/information/beam_model.hpp"
#include "csqmi/information/sensor_model.hpp"

using namespace csqmi::information;

TEST_CASE("sensor presets match the paper", "[information][sensor]") {
  const SensorModel rgbd = SensorModel::rgbd();
  CHECK(rgbd.numBeams() == 400);
  CHECK(rgbd.beam.z_min_m == 0.5);
  CHECK(rgbd.beam.z_max_m == 4.5);
  CHECK(rgbd.beam.sigma_m == 0.03);
  // Extreme beams sit half a sector inside the 58 x 48 deg field of view.
  double max_az = 0.0, max_el = 0.0;
  for (const auto& d : rgbd.S_directions) {
    CHECK(d.norm() == Approx(1.0).epsilon(1e-12));
    CHECK(d.x() > 0.0);  // x forward
    max_az = std::max(max_az, std::atan2(d.y(), d.x()) * 180.0 / M_PI);
    max_el = std::max(max_el, std::asin(d.z()) * 180.0 / M_PI);
  }
  CHECK(max_az == Approx(29.0 - 58.0 / 40.0).epsilon(1e-9));
  CHECK(max_el == Approx(24.0 - 48.0 / 40.0).epsilon(1e-9));

  const SensorModel omni = SensorModel::laser2dOmni();
  CHECK(omni.beam.z_min_m == 0.5);
  CHECK(omni.beam.z_max_m == 5.0);
  for (const auto& d : omni.S_directions) CHECK(d.z() == 0.0);
  const SensorModel l90 = SensorModel::laser2d90();
  CHECK(l90.numBeams() == 30);
  const double first = std::atan2(l90.S_directions.front().y(), l90.S_directions.front().x());
  const double last = std::atan2(l90.S_directions.back().y(), l90.S_directions.back().x());
  CHECK((last - first) * 180.0 / M_PI == Approx(90.0 - 3.0));
  CHECK(SensorModel::preset("laser2d_90").numBeams() == 30);
}

TEST_CASE("sensor validation names the bad fields", "[information][sensor]") {
  BeamParams b;
  b.sigma_m = -1.0;
  b.z_min_m = 5.0;
  try {
    b.validate();
    FAIL("no exception");
  } catch (const csqmi::InvalidArgument& e) {
    const std::string m = e.what();
    CHECK(m.find("sigma_m") != std::string::npos);
    CHECK(m.find("z_min_m") != std::string::npos);
  }
  SphericalGridConfig g;
  g.horizontal_beams = 0;
  g.vertical_fov_deg = 200.0;
  try {
    g.validate();
    FAIL("no exception");
  } catch (const csqmi::InvalidArgument& e) {
    const std::string m = e.what();
    CHECK(m.find("horizontal_beams") != std::string::npos);
    CHECK(m.find("vertical_fov_deg") != std::string::npos);
  }
  SensorModel s = SensorModel::rgbd();
  s.S_directions[7] = Eigen::Vector3d(2.0, 0.0, 0.0);
  CHECK_THROWS_WITH(s.validate(), Catch::Contains("S_directions[7]"));
  CHECK_THROWS_WITH(SensorModel::preset("sonar"), Catch::Contains("laser2d_omni"));
}

TEST_CASE("event indexing: e_0 is no hit, e_k is a first hit at cell k-1",
          "[information][events]") {
  CHECK(eventOfCell(0) == 1);
  CHECK(cellOfEvent(1) == 0);
  CHECK(kNoHitEvent == 0);
  BeamParams p;  // z 0.5 - 4.5
  // Cell 2 is certainly occupied; cells 0, 1 free: all mass on e_3.
  const BeamEvents e1 = beamEvents({{1.0, 0.0}, {1.1, 0.0}, {1.2, 1.0}, {1.3, 0.5}}, p);
  REQUIRE(e1.probability.size() == 5);
  CHECK(e1.probability[eventOfCell(2)] == 1.0);
  CHECK(e1.mean_m[eventOfCell(2)] == 1.2);
  CHECK(e1.probability[kNoHitEvent] == 0.0);
  CHECK(e1.probability[eventOfCell(3)] == 0.0);
  // Hand-computed table, with eq. (6) clamping at both ends.
  const BeamEvents e2 = beamEvents({{0.3, 0.5}, {2.0, 0.2}, {4.6, 0.4}}, p);
  CHECK(e2.probability[1] == Approx(0.5));
  CHECK(e2.probability[2] == Approx(0.5 * 0.2));
  CHECK(e2.probability[3] == Approx(0.5 * 0.8 * 0.4));
  CHECK(e2.probability[0] == Approx(0.5 * 0.8 * 0.6));
  CHECK(e2.mean_m[1] == 0.0);  // before z_min
  CHECK(e2.mean_m[2] == 2.0);
  CHECK(e2.mean_m[3] == 4.5);  // beyond z_max
  CHECK(e2.mean_m[0] == 4.5);
  double total = 0.0;
  for (double q : e2.probability) total += q;
  CHECK(total == Approx(1.0).epsilon(1e-15));
}

TEST_CASE("beam validation names the cell", "[information][events]") {
  BeamParams p;
  CHECK_THROWS_WITH(beamEvents({{1.0, 0.5}, {1.1, 1.5}}, p), Catch::Contains("cell 1"));
  CHECK_THROWS_WITH(beamEvents({{1.0, 0.5}, {0.9, 0.5}}, p), Catch::Contains("decreases"));
  CHECK_THROWS_WITH(beamEvents({{NAN, 0.5}}, p), Catch::Contains("cell 0"));
}
