#pragma once
// The report's data bundle: named binary sections, deflate-compressed and base64-encoded into the
// page. Layout before compression (little-endian; web/report.js reads it):
//   "CSQB" uint32 version (1) uint32 number of sections
//   per section: uint32 name length, name bytes, zero padding to a multiple of 8 from the start,
//                uint64 data length, data, zero padding to a multiple of 8
// so every section's data starts 8-byte aligned and typed arrays can view it in place.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace csqmi::report::detail {

class Bundle {
 public:
  void add(std::string_view name, const void* data, size_t bytes);
  void addText(std::string_view name, std::string_view text) {
    add(name, text.data(), text.size());
  }
  template <class T>
  void addArray(std::string_view name, const std::vector<T>& v) {
    add(name, v.data(), v.size() * sizeof(T));
  }
  [[nodiscard]] const std::vector<uint8_t>& bytes() const { return bytes_; }
  [[nodiscard]] size_t sections() const { return sections_; }
  /// zlib-wrapped deflate of bytes() (what the browser's DecompressionStream("deflate") reads).
  [[nodiscard]] std::vector<uint8_t> compressed(int level = 9) const;

 private:
  void pad();
  std::vector<uint8_t> bytes_;
  size_t sections_ = 0;
};

/// Standard base64 (RFC 4648, with padding).
[[nodiscard]] std::string base64(const uint8_t* data, size_t n);
[[nodiscard]] inline std::string base64(std::string_view s) {
  return base64(reinterpret_cast<const uint8_t*>(s.data()), s.size());
}

/// Appends an unsigned LEB128 varint.
inline void putVarint(std::vector<uint8_t>* out, uint64_t v) {
  while (v >= 0x80) {
    out->push_back(static_cast<uint8_t>(v | 0x80));
    v >>= 7;
  }
  out->push_back(static_cast<uint8_t>(v));
}
[[nodiscard]] inline uint64_t zigzag(int64_t v) {
  return (static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63);
}

}  // namespace csqmi::report::detail
