#pragma once
/// @file Range sensor models: a fan of beams plus the noise and range limits of
/// Charrow et al. 2015, eq. (6).
///
/// Sensor frame S: x forward, y left, z up (right-handed). A beam is a unit direction in S; the
/// sensor-to-world pose T_W_S rotates it into the world and its translation is the beam origin.
/// Spherical grids place beams at the centres of equal angular sectors: azimuth (about +z,
/// positive to the left) spans [-h/2, h/2], elevation (positive up) spans [-v/2, v/2].
#include <Eigen/Core>
#include <string>
#include <vector>

namespace csqmi::information {

/// Noise and range limits of one beam (Charrow et al. 2015, eq. (6)).
struct BeamParams {
  double sigma_m = 0.03;  ///< Standard deviation of the range noise (Sect. VI-C).
  double z_min_m = 0.5;   ///< Minimum range: a first hit nearer than this returns 0.
  double z_max_m = 4.5;   ///< Maximum range: no hit (or a hit beyond) returns z_max.
  /// Throws InvalidArgument naming every bad field: sigma > 0, 0 <= z_min < z_max, all finite.
  void validate() const;
};

/// A fan of beams on a regular azimuth x elevation grid.
struct SphericalGridConfig {
  double horizontal_fov_deg = 58.0;  ///< Full horizontal field of view, (0, 360].
  double vertical_fov_deg = 48.0;    ///< Full vertical field of view, [0, 180); 0 = planar.
  int horizontal_beams = 20;         ///< Beams per row (>= 1).
  int vertical_beams = 20;           ///< Rows (>= 1; must be 1 when vertical_fov_deg is 0).
  /// Throws InvalidArgument naming every bad field (also when horizontal_beams * vertical_beams
  /// exceeds 2^24).
  void validate() const;
};

/// A range sensor: beam directions in the sensor frame and the per-beam model.
struct SensorModel {
  std::string name = "custom";
  std::vector<Eigen::Vector3d> S_directions;  ///< Unit vectors in the sensor frame.
  BeamParams beam;

  /// Throws InvalidArgument naming every bad field (no beams, a direction that is not a finite
  /// unit vector, or a bad BeamParams field).
  void validate() const;
  [[nodiscard]] size_t numBeams() const { return S_directions.size(); }

  /// Beams at the centres of a spherical grid; row-major (elevation outer, azimuth inner), from
  /// the lowest row and the rightmost (most negative azimuth) beam. Validates both arguments.
  [[nodiscard]] static SensorModel fromSphericalGrid(const SphericalGridConfig& grid,
                                                     const BeamParams& beam,
                                                     std::string name = "custom");

  /// RGB-D camera of Charrow et al. 2015, Sect. VI-C: 58 x 48 deg, 20 x 20 beams,
  /// z 0.5 - 4.5 m, sigma 0.03 m.
  [[nodiscard]] static SensorModel rgbd();
  /// Omnidirectional planar laser of Fig. 1: 360 deg, `beams` beams (default 180, every 2 deg),
  /// z 0.5 - 5 m, sigma 0.03 m.
  [[nodiscard]] static SensorModel laser2dOmni(int beams = 180);
  /// Planar laser of Fig. 4: 30 beams over 90 deg, z 0.5 - 5 m, sigma 0.03 m.
  [[nodiscard]] static SensorModel laser2d90();
  /// A preset by name: "rgbd", "laser2d_omni", "laser2d_90". Throws InvalidArgument listing the
  /// known names otherwise.
  [[nodiscard]] static SensorModel preset(const std::string& name);
  /// Names accepted by preset().
  [[nodiscard]] static std::vector<std::string> presetNames();
};

}  // namespace csqmi::information
