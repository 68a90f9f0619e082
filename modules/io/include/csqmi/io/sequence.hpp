#pragma once
/// @file Sequences of scans with poses: a directory of PCDs (natural file-name order), a list of
/// PCD files, optionally with a TUM trajectory, or an OctoMap scan graph (.graph).
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "csqmi/core/pose.hpp"

namespace csqmi::io {

/// One scan: points in the sensor frame and the sensor-to-world pose.
struct Frame {
  std::string source;                   ///< file (and node, for .graph) it came from
  size_t index = 0;                     ///< position in the sequence
  double stamp_s = 0.0;                 ///< timestamp if known (TUM), else the index
  std::vector<Eigen::Vector3f> S_points;
  uint32_t width = 0, height = 0;       ///< organized size if any (height 1 = unorganized)
  Pose T_W_S = Pose::Identity();
};

/// One line of a TUM trajectory: `stamp tx ty tz qx qy qz qw`.
struct TumPose {
  double stamp_s;
  Pose T_W_S;
};

/// Reads a TUM trajectory ('#' comments and blank lines skipped). Throws ParseError naming the
/// file and line for a wrong field count, a non-number, a NaN or a zero quaternion.
[[nodiscard]] std::vector<TumPose> readTumTrajectory(const std::string& path);

/// Sorts strings in natural order ("2.pcd" < "10.pcd"; digit runs compare by value).
[[nodiscard]] bool naturalLess(const std::string& a, const std::string& b);

/// A sequence of frames loaded lazily, one at a time.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  [[nodiscard]] virtual size_t size() const = 0;
  /// Loads frame i (0-based). Throws IoError / ParseError naming the file.
  [[nodiscard]] virtual Frame frame(size_t i) const = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
};

/// Opens a sequence. `inputs`: one directory (all *.pcd inside, natural order), one or more .pcd
/// files (in the order given), or one .graph file. Poses come from each PCD's VIEWPOINT unless
/// `trajectory` names a TUM file, matched by index (its count must equal the frame count).
/// Throws IoError for a missing path or a directory without PCDs, InvalidArgument for a
/// trajectory count mismatch (both counts named) and ParseError for malformed files.
[[nodiscard]] std::unique_ptr<FrameSource> openSequence(const std::vector<std::string>& inputs,
                                                        const std::string& trajectory = "");

/// Reads every node of an OctoMap .graph file (byte layout: data/fixtures/octomap/GRAPH_FORMAT.md).
[[nodiscard]] std::vector<Frame> readScanGraph(const std::string& path);

}  // namespace csqmi::io
