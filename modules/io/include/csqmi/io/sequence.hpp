#pragma once
/// @file Sequences of scans with poses: a directory of PCDs (natural file-name order), a list of
/// PCD files, optionally with a TUM trajectory, or an OctoMap scan graph (.graph).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "csqmi/core/pose.hpp"

namespace csqmi::io {

/// One scan: points in the sensor frame and the sensor-to-world pose.
struct Frame {
  std::string source;    ///< file (and node, for .graph) it came from
  size_t index = 0;      ///< position in the sequence
  double stamp_s = 0.0;  ///< timestamp if known (TUM), else the index
  std::vector<Eigen::Vector3f> S_points;
  uint32_t width = 0, height = 0;  ///< organized size if any (height 1 = unorganized)
  /// Pose of the cloud's own frame in the world. For depth cameras (PCD logs) that is the OPTICAL
  /// frame (z forward, y down), not the x-forward sensor frame the information module scores: to
  /// score it, convert with csqmi::toSensor(csqmi::OpticalPose(frame.T_W_S))
  /// (core/robot_model.hpp).
  Pose T_W_S = Pose::Identity();
};

/// One line of a TUM trajectory: `stamp tx ty tz qx qy qz qw` (the stamp may be a frame index).
struct TumPose {
  double stamp_s = 0.0;
  Pose T_W_S = Pose::Identity();
};

/// Reads a TUM trajectory ('#' comments and blank lines skipped). Throws IoError when the file
/// cannot be read and ParseError naming the file and line for a wrong field count, a non-number,
/// a NaN or infinite value, or a zero quaternion.
[[nodiscard]] std::vector<TumPose> readTumTrajectory(const std::string& path);

/// Natural order ("2.pcd" < "10.pcd"; digit runs compare by value, other characters by byte).
/// Names that differ only in leading zeros fall back to plain byte order, so this is a strict
/// total order usable with std::sort.
[[nodiscard]] bool naturalLess(const std::string& a, const std::string& b);

/// A sequence of frames loaded lazily, one at a time.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  [[nodiscard]] virtual size_t size() const = 0;
  /// Loads frame i (0-based). Throws OutOfRange for i >= size() and IoError / ParseError naming
  /// the file.
  [[nodiscard]] virtual Frame frame(size_t i) const = 0;
  /// One line for logs: what the sequence is and where its poses come from.
  [[nodiscard]] virtual std::string describe() const = 0;
};

/// Opens a sequence. `inputs`: one directory (all *.pcd inside, natural order), one or more .pcd
/// files (in the order given), or one .graph file. Poses come from each PCD's VIEWPOINT (or the
/// .graph node poses) unless `trajectory` names a TUM file, matched by index (its count must
/// equal the frame count; its first column becomes Frame::stamp_s). Every PCD header is read and
/// validated here, so a malformed file fails at open rather than midway through mapping.
/// Throws IoError for a missing path or a directory without PCDs, InvalidArgument for an empty
/// input list, a mixed input list, or a trajectory count mismatch (both counts named), and
/// ParseError for malformed files.
[[nodiscard]] std::unique_ptr<FrameSource> openSequence(const std::vector<std::string>& inputs,
                                                        const std::string& trajectory = "");

/// The *.pcd files (extension case-insensitive) of a directory, in natural file-name order.
/// Throws IoError when the directory is missing, unreadable or holds no PCD file.
[[nodiscard]] std::vector<std::string> listPcdFiles(const std::string& directory);

/// Reads every node of an OctoMap .graph file (byte layout: data/fixtures/octomap/GRAPH_FORMAT.md),
/// in file order (node ids are ignored: log2graph writes them all as 0). Points are converted to
/// float, the pose is the node's sensor-to-world pose. Throws IoError or ParseError (naming the
/// byte offset) for truncated or inconsistent files; counts are checked against the file size
/// before anything is allocated.
[[nodiscard]] std::vector<Frame> readScanGraph(const std::string& path);

}  // namespace csqmi::io
