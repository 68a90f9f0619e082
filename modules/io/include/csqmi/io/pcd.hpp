#pragma once
/// @file PCD (Point Cloud Data, v0.5-0.7) reading and writing, without PCL's console-and-return-
/// -1 error style: every problem throws csqmi::ParseError naming the file and the header line.
///
/// Reads DATA ascii, binary and binary_compressed (LZF), any field layout that has float x, y, z
/// (XYZ, XYZRGB, XYZI, with normals, count > 1 fields, "_" padding fields, ...); organized clouds
/// keep their NaN points (the integrator drops and counts them).
///
/// Every size in a header is treated as untrusted: it is checked against the file's size (and,
/// for compressed data, against LZF's maximum expansion) before anything is allocated.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "csqmi/core/pose.hpp"

namespace csqmi::io {

/// Encoding of a PCD data section.
enum class PcdDataFormat { kAscii, kBinary, kBinaryCompressed };

/// One entry of FIELDS with its SIZE, TYPE and COUNT.
struct PcdField {
  std::string name;
  int size = 4;       ///< bytes per element: 1, 2, 4 or 8
  char type = 'F';    ///< 'F' float, 'I' signed, 'U' unsigned
  int count = 1;      ///< elements
  size_t offset = 0;  ///< byte offset in a binary point record
  /// Bytes of the whole field in one point record (size * count).
  [[nodiscard]] size_t bytes() const { return static_cast<size_t>(size) * count; }
};

/// A parsed and validated PCD header.
struct PcdHeader {
  std::string version;
  std::vector<PcdField> fields;
  uint32_t width = 0, height = 0;
  /// VIEWPOINT tx ty tz qw qx qy qz: the sensor-to-world pose.
  Eigen::Matrix<double, 7, 1> viewpoint =
      (Eigen::Matrix<double, 7, 1>() << 0, 0, 0, 1, 0, 0, 0).finished();
  bool has_viewpoint = false;
  size_t points = 0;
  PcdDataFormat data = PcdDataFormat::kAscii;
  size_t data_offset = 0;  ///< byte offset of the data section
  size_t point_bytes = 0;  ///< size of one binary point record
  int header_lines = 0;    ///< physical lines up to and including DATA
  [[nodiscard]] bool organized() const { return height > 1; }
  /// Index of the field called `name`, or -1.
  [[nodiscard]] int fieldIndex(const std::string& name) const;
};

/// A cloud in its sensor frame with its VIEWPOINT as T_W_S.
struct PcdCloud {
  PcdHeader header;
  std::vector<Eigen::Vector3f> points;  ///< NaN points kept (organized clouds)
  Pose T_W_S = Pose::Identity();        ///< from VIEWPOINT (identity when absent)
};

/// Working memory of a PCD read (the file's bytes, the decompressed data section, header tokens),
/// kept across calls so that reading one file after another allocates nothing once the buffers
/// have grown to the largest file. Its memory is never zero-filled. Keep one per reading thread;
/// a buffer set must not be used by two reads at the same time.
class PcdReadBuffers {
 public:
  PcdReadBuffers();
  ~PcdReadBuffers();
  PcdReadBuffers(PcdReadBuffers&&) noexcept;
  PcdReadBuffers& operator=(PcdReadBuffers&&) noexcept;
  PcdReadBuffers(const PcdReadBuffers&) = delete;
  PcdReadBuffers& operator=(const PcdReadBuffers&) = delete;
  /// Bytes currently held (for memory accounting).
  [[nodiscard]] size_t capacityBytes() const;
  struct Impl;  ///< Private to csqmi::io.
  [[nodiscard]] Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Parses only the header (reads no more of the file than the header). Throws IoError (missing /
/// unreadable) or ParseError.
[[nodiscard]] PcdHeader readPcdHeader(const std::string& path);

/// Reads the whole cloud (x, y, z of every point). Throws IoError or ParseError, e.g. for a
/// garbled or truncated header, fewer points than declared, corrupted compressed data, or a
/// VIEWPOINT with a zero or non-finite quaternion.
[[nodiscard]] PcdCloud readPcd(const std::string& path);

/// readPcd into an existing cloud: `cloud->header`, `cloud->points` and `cloud->T_W_S` are
/// overwritten, and `cloud->points` keeps its capacity (it is not zero-filled first). With
/// `buffers`, the file and decompression buffers are reused too; binary x y z files are read
/// straight into `cloud->points`. Same result and errors as readPcd; after a throw `*cloud` holds
/// unspecified (valid) values.
void readPcdInto(const std::string& path, PcdCloud* cloud, PcdReadBuffers* buffers = nullptr);

/// The same into caller storage: the header into `*header` and the points into `*points`
/// (capacity kept). For containers other than PcdCloud (e.g. io::Frame).
void readPcdInto(const std::string& path, PcdHeader* header, std::vector<Eigen::Vector3f>* points,
                 PcdReadBuffers* buffers = nullptr);

/// Writes x y z (float) plus an optional float field (e.g. "probability") per point, DATA binary,
/// atomically, with `viewpoint` as VIEWPOINT. `extra` must be empty or have one value per point,
/// and `extra_name` must then be a plain word other than x, y, z. Throws InvalidArgument for bad
/// arguments and IoError when the file cannot be written (no file is left behind then).
void writePcd(const std::string& path, const std::vector<Eigen::Vector3f>& points,
              const std::vector<float>& extra = {}, const std::string& extra_name = "",
              const Pose& viewpoint = Pose::Identity());

/// LZF decompression as used by PCD binary_compressed. Returns false on corrupt input or when the
/// output does not come to exactly `out_size` bytes. Never reads or writes out of bounds.
[[nodiscard]] bool lzfDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size);

/// LZF never expands more than this: a 3-byte back reference yields at most 264 bytes.
inline constexpr size_t kLzfMaxExpansion = 88;

}  // namespace csqmi::io
