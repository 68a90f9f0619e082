#pragma once
/// @file The synthetic benchmark scene of the mapping benchmarks (docs/mapping_results.md): a 640 x
/// 480 pinhole camera (fx = fy = 525, cx = 319.5, cy = 239.5) inside an axis-aligned box room x in
/// [-1.03, 5.97], y in [-1.97, 1.93], z in [-0.96, 1.47]; scan k = 0..19 from sensor origin (0.02
/// k, 0, 0.2) looking along +x, yawed 0.5 k degrees. Every pixel's ray hits the box; the walls are
/// off the 0.1 m grid, and the far wall (~6 m) is beyond the 4.5 m max range, so about half of the
/// rays only clear space. Used by bench/mapping and by the OctoMap agreement test (tests/mapping).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "csqmi/core/pose.hpp"

namespace csqmi::test {

struct SyntheticScan {
  std::vector<Eigen::Vector3f> S_points;  ///< sensor (optical) frame: x right, y down, z forward
  Pose T_W_S = Pose::Identity();
};

/// Box room bounds, metres.
inline constexpr double kRoomMin[3] = {-1.03, -1.97, -0.96};
inline constexpr double kRoomMax[3] = {5.97, 1.93, 1.47};

/// Scan k of the synthetic room sequence (k = 0..19 in the benchmark). `origin_offset` moves the
/// sensor off the cell borders the benchmark's origins lie on.
inline SyntheticScan syntheticRoomScan(
    int k, const Eigen::Vector3d& origin_offset = Eigen::Vector3d::Zero(), int width = 640,
    int height = 480) {
  constexpr double kFx = 525.0, kFy = 525.0, kCx = 319.5, kCy = 239.5;
  constexpr double kPi = 3.14159265358979323846;
  SyntheticScan scan;
  // Optical frame (z forward, x right, y down) to body frame (x forward, y left, z up), then yaw.
  Eigen::Matrix3d R_B_O;
  R_B_O << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const double yaw = 0.5 * k * kPi / 180.0;
  const Eigen::Matrix3d R_W_S = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix() * R_B_O;
  const Eigen::Vector3d origin = Eigen::Vector3d(0.02 * k, 0.0, 0.2) + origin_offset;
  scan.T_W_S.linear() = R_W_S;
  scan.T_W_S.translation() = origin;
  scan.S_points.reserve(static_cast<size_t>(width) * height);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3d d_S((u - kCx) / kFx, (v - kCy) / kFy, 1.0);
      const Eigen::Vector3d d_W = R_W_S * d_S;
      // Ray parameter of the first wall hit from inside the box.
      double t = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        if (d_W[a] > 0.0) t = std::min(t, (kRoomMax[a] - origin[a]) / d_W[a]);
        if (d_W[a] < 0.0) t = std::min(t, (kRoomMin[a] - origin[a]) / d_W[a]);
      }
      scan.S_points.push_back((t * d_S).cast<float>());
    }
  }
  return scan;
}

/// The 20 scans of the benchmark sequence.
inline std::vector<SyntheticScan> syntheticRoomSequence(int scans = 20) {
  std::vector<SyntheticScan> out;
  out.reserve(scans);
  for (int k = 0; k < scans; ++k) out.push_back(syntheticRoomScan(k));
  return out;
}

}  // namespace csqmi::test
