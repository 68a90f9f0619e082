#pragma once
// Private helpers of csqmi::io: file reading with IoError, reusable byte buffers and checked
// arithmetic. Not installed. (Text parsing and byte order: csqmi/internal/text.hpp and
// byte_order.hpp, shared with the other modules.)
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "csqmi/core/pose.hpp"

namespace csqmi::io {
struct PcdHeader;
class PcdReadBuffers;
}  // namespace csqmi::io

namespace csqmi::io::detail {

/// A header owned by `buffers`, for readers that need the header only while reading (frames).
[[nodiscard]] PcdHeader& scratchHeader(PcdReadBuffers& buffers);

/// The pose of a parsed (hence validated) VIEWPOINT.
[[nodiscard]] Pose pcdViewpointPose(const PcdHeader& header);

/// Throws IoError unless `path` names an existing regular file.
void requireRegularFile(const std::string& path);

/// Reads the whole file. Throws IoError when it is missing, not a regular file or unreadable.
[[nodiscard]] std::vector<uint8_t> readWholeFile(const std::string& path);

/// Reads at most `max_bytes` from the start of the file; `*at_eof` tells whether that was all.
[[nodiscard]] std::vector<uint8_t> readFilePrefix(const std::string& path, size_t max_bytes,
                                                  bool* at_eof);

/// A byte buffer that keeps its memory across uses and never zero-fills it: the PCD reader
/// overwrites every byte it asks for, and zero-filling a fresh multi-megabyte buffer per frame
/// (std::vector's resize) cost as much as reading the file (issue 9's profile).
class ByteBuffer {
 public:
  [[nodiscard]] uint8_t* data() { return data_.get(); }
  [[nodiscard]] const uint8_t* data() const { return data_.get(); }
  [[nodiscard]] size_t size() const { return size_; }
  [[nodiscard]] size_t capacity() const { return capacity_; }
  /// Sets the size to `n`; the contents are unspecified (not zeroed, not kept on growth).
  void resizeUninitialized(size_t n) {
    if (n > capacity_) grow(n, false);
    size_ = n;
  }
  /// Sets the size to `n`, keeping the first min(size(), n) bytes; new bytes are unspecified.
  void resizeKeep(size_t n) {
    if (n > capacity_) grow(n, true);
    size_ = n;
  }

 private:
  void grow(size_t n, bool keep) {
    // Some head room: frames of a sequence differ a little in size.
    const size_t cap = n + n / 8;
    std::unique_ptr<uint8_t[]> fresh(new uint8_t[cap]);  // default-initialised: not zeroed
    if (keep && size_ > 0) std::memcpy(fresh.get(), data_.get(), size_);
    data_ = std::move(fresh);
    capacity_ = cap;
  }
  std::unique_ptr<uint8_t[]> data_;
  size_t size_ = 0;
  size_t capacity_ = 0;
};

/// A regular file open for reading through POSIX calls (no stream buffer, no allocation),
/// closed on destruction. Errors are IoError with the same messages as requireRegularFile.
class InputFile {
 public:
  explicit InputFile(const std::string& path);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  [[nodiscard]] uint64_t size() const { return size_; }
  /// Reads exactly `n` bytes at byte `offset` into `dst`. Throws IoError on a short read.
  void readAt(uint64_t offset, void* dst, size_t n) const;

 private:
  const std::string& path_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

/// a * b, false on overflow.
[[nodiscard]] inline bool mulChecked(uint64_t a, uint64_t b, uint64_t* out) {
  if (a != 0 && b > std::numeric_limits<uint64_t>::max() / a) return false;
  *out = a * b;
  return true;
}

/// makePose for a pose read from a file (makePose copes with quaternions whose components are
/// huge, e.g. 1e300: regression inputs in tests/fuzz/corpus/{pcd,tum,graph}/regressions/).
/// Callers reject zero and non-finite quaternions before calling.
[[nodiscard]] Pose poseFromFile(const Eigen::Vector3d& translation, Eigen::Quaterniond q,
                                const char* what);

}  // namespace csqmi::io::detail
