#pragma once
// Private: little-endian encoding of the map file's fields, whatever the host's byte order (the
// same scheme as csqmi::io's io_detail helpers, which mapping cannot use: io depends on mapping).
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace csqmi::mapping::detail {

/// Writes `v` (an integer or floating-point type of 1, 2, 4 or 8 bytes) to p[0 .. sizeof(T))
/// least significant byte first; floats by their IEEE-754 bit pattern.
template <class T>
inline void storeLe(T v, uint8_t* p) {
  static_assert(std::is_arithmetic_v<T>);
  using U =
      std::conditional_t<sizeof(T) == 8, uint64_t,
                         std::conditional_t<sizeof(T) == 4, uint32_t,
                                            std::conditional_t<sizeof(T) == 2, uint16_t, uint8_t>>>;
  static_assert(sizeof(U) == sizeof(T));
  U bits;
  std::memcpy(&bits, &v, sizeof bits);
  for (size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<uint8_t>((bits >> (8 * i)) & 0xFFu);
}

/// Reads a T stored by storeLe.
template <class T>
[[nodiscard]] inline T loadLe(const uint8_t* p) {
  static_assert(std::is_arithmetic_v<T>);
  using U =
      std::conditional_t<sizeof(T) == 8, uint64_t,
                         std::conditional_t<sizeof(T) == 4, uint32_t,
                                            std::conditional_t<sizeof(T) == 2, uint16_t, uint8_t>>>;
  static_assert(sizeof(U) == sizeof(T));
  U bits = 0;
  for (size_t i = 0; i < sizeof(T); ++i) bits |= static_cast<U>(static_cast<U>(p[i]) << (8 * i));
  T v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

}  // namespace csqmi::mapping::detail
