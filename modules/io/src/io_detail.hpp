#pragma once
// Private helpers of csqmi::io: file reading with IoError, locale-independent number parsing,
// little-endian decoding and checked arithmetic. Not installed.
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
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

/// Parses the whole token as a number (C locale, no exceptions). A leading '+' is accepted.
template <class T>
[[nodiscard]] bool parseNumber(std::string_view token, T* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  std::from_chars_result r;
  if constexpr (std::is_floating_point_v<T>) {
    r = std::from_chars(token.data(), end, *value, std::chars_format::general);
  } else {
    r = std::from_chars(token.data(), end, *value);
  }
  return r.ec == std::errc() && r.ptr == end;
}

/// Walks the lines of a text ('\n'-separated; a final line without '\n' counts), keeping the
/// 1-based number of the last line returned and the offset just past it.
class LineCursor {
 public:
  /// Starts at byte `start`, which is the beginning of line `lines_before + 1`.
  explicit LineCursor(std::string_view text, size_t start = 0, int lines_before = 0)
      : text_(text), pos_(start), line_no_(lines_before) {}
  /// The next line without its '\n'; false at the end of the text.
  bool next(std::string_view* line) {
    if (pos_ >= text_.size()) return false;
    size_t eol = text_.find('\n', pos_);
    if (eol == std::string_view::npos) eol = text_.size();
    *line = text_.substr(pos_, eol - pos_);
    pos_ = eol < text_.size() ? eol + 1 : text_.size();
    ++line_no_;
    return true;
  }
  [[nodiscard]] int lineNumber() const { return line_no_; }
  [[nodiscard]] size_t position() const { return pos_; }

 private:
  std::string_view text_;
  size_t pos_;
  int line_no_;
};

/// Splits on spaces, tabs and carriage returns.
inline void splitTokens(std::string_view line, std::vector<std::string_view>* tokens) {
  tokens->clear();
  size_t i = 0;
  const size_t n = line.size();
  while (i < n) {
    while (i < n && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const size_t start = i;
    while (i < n && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) tokens->push_back(line.substr(start, i - start));
  }
}

[[nodiscard]] inline uint32_t loadU32Le(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}
[[nodiscard]] inline uint64_t loadU64Le(const uint8_t* p) {
  return static_cast<uint64_t>(loadU32Le(p)) | (static_cast<uint64_t>(loadU32Le(p + 4)) << 32);
}
[[nodiscard]] inline float loadF32Le(const uint8_t* p) {
  const uint32_t bits = loadU32Le(p);
  float v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}
[[nodiscard]] inline double loadF64Le(const uint8_t* p) {
  const uint64_t bits = loadU64Le(p);
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}
inline void appendU32Le(std::string* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
}
inline void appendF32Le(std::string* out, float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  appendU32Le(out, bits);
}

/// a * b, false on overflow.
[[nodiscard]] inline bool mulChecked(uint64_t a, uint64_t b, uint64_t* out) {
  if (a != 0 && b > std::numeric_limits<uint64_t>::max() / a) return false;
  *out = a * b;
  return true;
}

/// Lower-case copy.
[[nodiscard]] std::string toLower(std::string s);

/// makePose for a pose read from a file (makePose copes with quaternions whose components are
/// huge, e.g. 1e300: regression inputs in tests/fuzz/corpus/{pcd,tum,graph}/regressions/).
/// Callers reject zero and non-finite quaternions before calling.
[[nodiscard]] Pose poseFromFile(const Eigen::Vector3d& translation, Eigen::Quaterniond q,
                                const char* what);

}  // namespace csqmi::io::detail
