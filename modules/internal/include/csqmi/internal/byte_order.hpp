#pragma once
/// @file Explicit byte-order encoding of binary file fields, whatever the host's byte order
/// (internal: not installed). Every binary format csqmi reads or writes (its map file, the
/// observable-mask cache, PCD binary data, OctoMap .graph / .ot, STL, PLY) goes through these.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

// Hidden: linked into several shared modules, these symbols must not be exported by any of them.
#pragma GCC visibility push(hidden)

namespace csqmi::internal {

namespace byte_order_detail {
/// The unsigned integer of T's size (T: an arithmetic type of 1, 2, 4 or 8 bytes).
template <class T>
using Bits =
    std::conditional_t<sizeof(T) == 8, uint64_t,
                       std::conditional_t<sizeof(T) == 4, uint32_t,
                                          std::conditional_t<sizeof(T) == 2, uint16_t, uint8_t>>>;

template <class T>
[[nodiscard]] inline Bits<T> bitsOf(T v) {
  static_assert(std::is_arithmetic_v<T> && sizeof(Bits<T>) == sizeof(T));
  Bits<T> bits;
  std::memcpy(&bits, &v, sizeof bits);
  return bits;
}

template <class T>
[[nodiscard]] inline T fromBits(Bits<T> bits) {
  static_assert(std::is_arithmetic_v<T> && sizeof(Bits<T>) == sizeof(T));
  T v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}
}  // namespace byte_order_detail

/// Writes `v` (an integer or floating-point type of 1, 2, 4 or 8 bytes) to p[0 .. sizeof(T))
/// least significant byte first; floats by their IEEE-754 bit pattern.
template <class T>
inline void storeLe(T v, uint8_t* p) {
  const auto bits = byte_order_detail::bitsOf(v);
  for (size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<uint8_t>((bits >> (8 * i)) & 0xFFu);
}

/// Reads a T stored least significant byte first (as storeLe writes it).
template <class T>
[[nodiscard]] inline T loadLe(const uint8_t* p) {
  using U = byte_order_detail::Bits<T>;
  U bits = 0;
  for (size_t i = 0; i < sizeof(T); ++i) bits |= static_cast<U>(static_cast<U>(p[i]) << (8 * i));
  return byte_order_detail::fromBits<T>(bits);
}

/// Reads a T stored most significant byte first (PLY's binary_big_endian).
template <class T>
[[nodiscard]] inline T loadBe(const uint8_t* p) {
  using U = byte_order_detail::Bits<T>;
  U bits = 0;
  for (size_t i = 0; i < sizeof(T); ++i) {
    bits |= static_cast<U>(static_cast<U>(p[i]) << (8 * (sizeof(T) - 1 - i)));
  }
  return byte_order_detail::fromBits<T>(bits);
}

/// loadLe / loadBe on bytes held as char (std::string, std::string_view data).
template <class T>
[[nodiscard]] inline T loadLe(const char* p) {
  return loadLe<T>(reinterpret_cast<const uint8_t*>(p));
}
template <class T>
[[nodiscard]] inline T loadBe(const char* p) {
  return loadBe<T>(reinterpret_cast<const uint8_t*>(p));
}

/// Appends `v` to `out` as storeLe encodes it.
template <class T>
inline void appendLe(std::string* out, T v) {
  uint8_t b[sizeof(T)];
  storeLe(v, b);
  out->append(reinterpret_cast<const char*>(b), sizeof b);
}

}  // namespace csqmi::internal

#pragma GCC visibility pop
