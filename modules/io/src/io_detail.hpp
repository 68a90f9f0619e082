#pragma once
// Private helpers of csqmi::io: file reading with IoError, locale-independent number parsing,
// little-endian decoding and checked arithmetic. Not installed.
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace csqmi::io::detail {

/// Throws IoError unless `path` names an existing regular file.
void requireRegularFile(const std::string& path);

/// Reads the whole file. Throws IoError when it is missing, not a regular file or unreadable.
[[nodiscard]] std::vector<uint8_t> readWholeFile(const std::string& path);

/// Reads at most `max_bytes` from the start of the file; `*at_eof` tells whether that was all.
[[nodiscard]] std::vector<uint8_t> readFilePrefix(const std::string& path, size_t max_bytes,
                                                  bool* at_eof);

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

}  // namespace csqmi::io::detail
