// LZF decompression (the format of liblzf by Marc Lehmann, which PCL uses for binary_compressed).
// Instruction stream: a control byte c; c < 32 means a literal run of c + 1 bytes; otherwise a
// back reference of length (c >> 5) + 2 (length 7 takes one more byte added to it), at distance
// ((c & 31) << 8) + next byte + 1 behind the output position.
#include <cstdint>
#include <cstring>

#include "csqmi/io/pcd.hpp"

namespace csqmi::io {

bool lzfDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size) {
  size_t ip = 0;
  size_t op = 0;
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const size_t len = ctrl + 1u;
      if (in_size - ip < len || out_size - op < len) return false;
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
    } else {
      size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_size) return false;
        len += in[ip++];
      }
      if (ip >= in_size) return false;
      const size_t distance = ((static_cast<size_t>(ctrl & 31u) << 8) | in[ip++]) + 1u;
      len += 2;
      if (distance > op || out_size - op < len) return false;
      const size_t ref = op - distance;
      if (distance >= len) {
        std::memcpy(out + op, out + ref, len);
      } else {
        // Byte by byte on purpose: the reference overlaps the bytes being written (a run).
        for (size_t i = 0; i < len; ++i) out[op + i] = out[ref + i];
      }
      op += len;
    }
  }
  return op == out_size;
}

}  // namespace csqmi::io
