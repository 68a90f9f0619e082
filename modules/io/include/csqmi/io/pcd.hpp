#pragma once
/// @file PCD (Point Cloud Data, v0.5-0.7) reading and writing, without PCL's console-and-return-
/// -1 error style: every problem throws csqmi::ParseError naming the file and the header line.
///
/// Reads DATA ascii, binary and binary_compressed (LZF), any field layout that has float x, y, z
/// (XYZ, XYZRGB, XYZI, with normals, ...); organized clouds keep their NaN points (the integrator
/// drops and counts them).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "csqmi/core/pose.hpp"

namespace csqmi::io {

enum class PcdDataFormat { kAscii, kBinary, kBinaryCompressed };

struct PcdField {
  std::string name;
  int size = 4;      ///< bytes per element: 1, 2, 4 or 8
  char type = 'F';   ///< 'F' float, 'I' signed, 'U' unsigned
  int count = 1;     ///< elements
  size_t offset = 0; ///< byte offset in a binary point record
};

struct PcdHeader {
  std::string version;
  std::vector<PcdField> fields;
  uint32_t width = 0, height = 0;
  /// VIEWPOINT tx ty tz qw qx qy qz: the sensor-to-world pose.
  Eigen::Matrix<double, 7, 1> viewpoint = (Eigen::Matrix<double, 7, 1>() << 0, 0, 0, 1, 0, 0, 0).finished();
  bool has_viewpoint = false;
  size_t points = 0;
  PcdDataFormat data = PcdDataFormat::kAscii;
  size_t data_offset = 0;    ///< byte offset of the data section
  size_t point_bytes = 0;    ///< size of one binary point record
  int header_lines = 0;
  [[nodiscard]] bool organized() const { return height > 1; }
};

/// A cloud in its sensor frame with its VIEWPOINT as T_W_S.
struct PcdCloud {
  PcdHeader header;
  std::vector<Eigen::Vector3f> points;  ///< NaN points kept (organized clouds)
  Pose T_W_S = Pose::Identity();        ///< from VIEWPOINT (identity when absent)
};

/// Parses only the header. Throws IoError (missing / unreadable) or ParseError.
[[nodiscard]] PcdHeader readPcdHeader(const std::string& path);

/// Reads the whole cloud (x, y, z of every point). Throws IoError or ParseError, e.g. for a
/// garbled or truncated header, fewer points than declared, corrupted compressed data, or a
/// VIEWPOINT with a zero or non-finite quaternion.
[[nodiscard]] PcdCloud readPcd(const std::string& path);

/// Writes x y z (float) plus an optional float field (e.g. "probability") per point, DATA binary,
/// atomically. `extra` must be empty or have one value per point.
void writePcd(const std::string& path, const std::vector<Eigen::Vector3f>& points,
              const std::vector<float>& extra = {}, const std::string& extra_name = "",
              const Pose& viewpoint = Pose::Identity());

/// LZF decompression as used by PCD binary_compressed. Returns false on corrupt input or when the
/// output does not come to exactly `out_size` bytes.
[[nodiscard]] bool lzfDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size);

}  // namespace csqmi::io
