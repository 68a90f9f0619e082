#include "bundle.hpp"

#include <zlib.h>

#include <cstring>

#include "csqmi/core/error.hpp"

namespace csqmi::report::detail {

namespace {
void putU32(std::vector<uint8_t>* b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b->push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void putU64(std::vector<uint8_t>* b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b->push_back(static_cast<uint8_t>(v >> (8 * i)));
}
}  // namespace

void Bundle::pad() {
  while (bytes_.size() % 8 != 0) bytes_.push_back(0);
}

void Bundle::add(std::string_view name, const void* data, size_t n) {
  if (bytes_.empty()) {
    bytes_ = {'C', 'S', 'Q', 'B'};
    putU32(&bytes_, 1);
    putU32(&bytes_, 0);  // section count, patched below
    pad();
  }
  putU32(&bytes_, static_cast<uint32_t>(name.size()));
  bytes_.insert(bytes_.end(), name.begin(), name.end());
  pad();
  putU64(&bytes_, n);
  const size_t at = bytes_.size();
  bytes_.resize(at + n);
  if (n > 0) std::memcpy(bytes_.data() + at, data, n);
  pad();
  ++sections_;
  const uint32_t c = static_cast<uint32_t>(sections_);
  for (int i = 0; i < 4; ++i) bytes_[8 + i] = static_cast<uint8_t>(c >> (8 * i));
}

std::vector<uint8_t> Bundle::compressed(int level) const {
  uLongf n = compressBound(static_cast<uLong>(bytes_.size()));
  std::vector<uint8_t> out(n);
  const int rc = compress2(out.data(), &n, bytes_.data(), static_cast<uLong>(bytes_.size()), level);
  if (rc != Z_OK) throw IoError("report: zlib compress2 failed (" + std::to_string(rc) + ")");
  out.resize(n);
  return out;
}

std::string base64(const uint8_t* d, size_t n) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string s;
  s.reserve((n + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const uint32_t v = (uint32_t{d[i]} << 16) | (uint32_t{d[i + 1]} << 8) | d[i + 2];
    s += k[v >> 18];
    s += k[(v >> 12) & 63];
    s += k[(v >> 6) & 63];
    s += k[v & 63];
  }
  if (i + 1 == n) {
    const uint32_t v = uint32_t{d[i]} << 16;
    s += k[v >> 18];
    s += k[(v >> 12) & 63];
    s += "==";
  } else if (i + 2 == n) {
    const uint32_t v = (uint32_t{d[i]} << 16) | (uint32_t{d[i + 1]} << 8);
    s += k[v >> 18];
    s += k[(v >> 12) & 63];
    s += k[(v >> 6) & 63];
    s += '=';
  }
  return s;
}

}  // namespace csqmi::report::detail
