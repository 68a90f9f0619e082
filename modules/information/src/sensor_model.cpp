#include "csqmi/information/sensor_model.hpp"

#include <cmath>
#include <cstdint>
#include <string>

#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"
#include "csqmi/internal/constants.hpp"

namespace csqmi::information {

using internal::kDegToRad;

void BeamParams::validate() const {
  Validator v("BeamParams");
  v.requirePositive(sigma_m, "sigma_m");
  v.requireNonNegative(z_min_m, "z_min_m");
  v.requirePositive(z_max_m, "z_max_m");
  if (std::isfinite(z_min_m) && std::isfinite(z_max_m)) {
    v.check(z_min_m < z_max_m, "z_min_m", "must be below z_max_m");
  }
  v.throwIfInvalid();
}

void SphericalGridConfig::validate() const {
  Validator v("SphericalGridConfig");
  v.check(
      std::isfinite(horizontal_fov_deg) && horizontal_fov_deg > 0.0 && horizontal_fov_deg <= 360.0,
      "horizontal_fov_deg", "must lie in (0, 360]");
  v.check(std::isfinite(vertical_fov_deg) && vertical_fov_deg >= 0.0 && vertical_fov_deg < 180.0,
          "vertical_fov_deg", "must lie in [0, 180)");
  v.check(horizontal_beams >= 1, "horizontal_beams", "must be >= 1");
  v.check(vertical_beams >= 1, "vertical_beams", "must be >= 1");
  // Each beam costs a direction (24 bytes) and a raycast per pose: 2^24 beams is far beyond any
  // real sensor, and a larger product only ended in std::bad_alloc.
  v.check(!(horizontal_beams >= 1 && vertical_beams >= 1 &&
            int64_t{horizontal_beams} * vertical_beams > (int64_t{1} << 24)),
          "horizontal_beams * vertical_beams", "must be at most 16777216");
  v.check(!(vertical_fov_deg == 0.0 && vertical_beams != 1), "vertical_beams",
          "must be 1 for a planar sensor (vertical_fov_deg = 0)");
  v.throwIfInvalid();
}

void SensorModel::validate() const {
  Validator v("SensorModel '" + name + "'");
  v.check(!S_directions.empty(), "S_directions", "must hold at least one beam");
  for (size_t i = 0; i < S_directions.size(); ++i) {
    const Eigen::Vector3d& d = S_directions[i];
    v.check(d.allFinite() && std::abs(d.norm() - 1.0) < 1e-9,
            "S_directions[" + std::to_string(i) + "]", "must be a finite unit vector");
  }
  try {
    beam.validate();
  } catch (const InvalidArgument& e) {
    v.check(false, "beam", std::string("is invalid: ") + e.what());
  }
  v.throwIfInvalid();
}

SensorModel SensorModel::fromSphericalGrid(const SphericalGridConfig& grid, const BeamParams& beam,
                                           std::string name) {
  grid.validate();
  beam.validate();
  SensorModel m;
  m.name = std::move(name);
  m.beam = beam;
  m.S_directions.reserve(static_cast<size_t>(grid.horizontal_beams) * grid.vertical_beams);
  const double dh = grid.horizontal_fov_deg / grid.horizontal_beams;
  const double dv = grid.vertical_fov_deg / grid.vertical_beams;
  for (int r = 0; r < grid.vertical_beams; ++r) {
    const double el = (-0.5 * grid.vertical_fov_deg + (r + 0.5) * dv) * kDegToRad;
    for (int c = 0; c < grid.horizontal_beams; ++c) {
      const double az = (-0.5 * grid.horizontal_fov_deg + (c + 0.5) * dh) * kDegToRad;
      m.S_directions.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                  std::sin(el));
      m.S_directions.back().normalize();
    }
  }
  m.validate();
  return m;
}

SensorModel SensorModel::rgbd() {
  SphericalGridConfig g;  // 58 x 48 deg, 20 x 20 (Sect. VI-C)
  BeamParams b;           // 0.5 - 4.5 m, sigma 0.03 m
  return fromSphericalGrid(g, b, "rgbd");
}

SensorModel SensorModel::laser2dOmni(int beams) {
  SphericalGridConfig g;
  g.horizontal_fov_deg = 360.0;
  g.vertical_fov_deg = 0.0;
  g.horizontal_beams = beams;
  g.vertical_beams = 1;
  BeamParams b;
  b.z_min_m = 0.5;  // Fig. 1
  b.z_max_m = 5.0;
  return fromSphericalGrid(g, b, "laser2d_omni");
}

SensorModel SensorModel::laser2d90() {
  SphericalGridConfig g;
  g.horizontal_fov_deg = 90.0;  // Fig. 4: 30 beams over 90 deg
  g.vertical_fov_deg = 0.0;
  g.horizontal_beams = 30;
  g.vertical_beams = 1;
  BeamParams b;
  b.z_min_m = 0.5;
  b.z_max_m = 5.0;
  return fromSphericalGrid(g, b, "laser2d_90");
}

std::vector<std::string> SensorModel::presetNames() {
  return {"rgbd", "laser2d_omni", "laser2d_90"};
}

SensorModel SensorModel::preset(const std::string& name) {
  if (name == "rgbd") return rgbd();
  if (name == "laser2d_omni") return laser2dOmni();
  if (name == "laser2d_90") return laser2d90();
  std::string known;
  for (const auto& n : presetNames()) known += (known.empty() ? "" : ", ") + n;
  throw InvalidArgument("unknown sensor preset '" + name + "' (known: " + known + ")");
}

}  // namespace csqmi::information
