// Explicit little- and big-endian encoding (csqmi/internal/byte_order.hpp) against byte patterns
// worked out by hand from IEEE-754 and two's complement, whatever the host's byte order.
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

#include "csqmi/internal/byte_order.hpp"

using namespace csqmi::internal;

namespace {
template <class T, size_t N>
std::array<uint8_t, N> le(T v) {
  static_assert(sizeof(T) == N);
  std::array<uint8_t, N> b{};
  storeLe(v, b.data());
  return b;
}
}  // namespace

TEST_CASE("little-endian bytes of known values") {
  using B4 = std::array<uint8_t, 4>;
  using B8 = std::array<uint8_t, 8>;
  // 1.0f = sign 0, exponent 127, mantissa 0: 0x3F800000.
  CHECK(le<float, 4>(1.0f) == B4{0x00, 0x00, 0x80, 0x3F});
  // -2.0 = 0xC000000000000000.
  CHECK(le<double, 8>(-2.0) == B8{0, 0, 0, 0, 0, 0, 0, 0xC0});
  // 0.1 = 0x3FB999999999999A.
  CHECK(le<double, 8>(0.1) == B8{0x9A, 0x99, 0x99, 0x99, 0x99, 0x99, 0xB9, 0x3F});
  CHECK(le<uint32_t, 4>(0x01020304u) == B4{0x04, 0x03, 0x02, 0x01});
  CHECK(le<int32_t, 4>(-2) == B4{0xFE, 0xFF, 0xFF, 0xFF});
  CHECK((le<int16_t, 2>(-32768) == std::array<uint8_t, 2>{0x00, 0x80}));
  CHECK((le<uint64_t, 8>(0x0102030405060708ull) == B8{8, 7, 6, 5, 4, 3, 2, 1}));

  const uint8_t f[4] = {0x00, 0x00, 0x80, 0x3F};
  CHECK(loadLe<float>(f) == 1.0f);
  const uint8_t d[8] = {0x9A, 0x99, 0x99, 0x99, 0x99, 0x99, 0xB9, 0x3F};
  CHECK(loadLe<double>(d) == 0.1);
  const uint8_t i16[2] = {0xFE, 0xFF};
  CHECK(loadLe<int16_t>(i16) == -2);
  CHECK(loadLe<uint16_t>(i16) == 0xFFFE);
  const uint8_t u8[1] = {0xAB};
  CHECK(loadLe<uint8_t>(u8) == 0xAB);
  CHECK(loadLe<int8_t>(u8) == static_cast<int8_t>(-85));
  // The char overload reads the same bytes.
  const char fc[4] = {0x00, 0x00, static_cast<char>(0x80), 0x3F};
  CHECK(loadLe<float>(fc) == 1.0f);
}

TEST_CASE("big-endian bytes of known values") {
  const uint8_t f[4] = {0x3F, 0x80, 0x00, 0x00};
  CHECK(loadBe<float>(f) == 1.0f);
  const uint8_t d[8] = {0xC0, 0, 0, 0, 0, 0, 0, 0};
  CHECK(loadBe<double>(d) == -2.0);
  const uint8_t u32[4] = {0x01, 0x02, 0x03, 0x04};
  CHECK(loadBe<uint32_t>(u32) == 0x01020304u);
  CHECK(loadLe<uint32_t>(u32) == 0x04030201u);
  const uint8_t i16[2] = {0xFF, 0xFE};
  CHECK(loadBe<int16_t>(i16) == -2);
  const uint8_t u64[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  CHECK(loadBe<uint64_t>(u64) == 0x0102030405060708ull);
}

TEST_CASE("store and load round-trip every bit pattern class, special floats included") {
  std::mt19937_64 g(7);
  for (int i = 0; i < 1000; ++i) {
    const uint64_t bits = g();
    uint8_t b[8];
    storeLe(bits, b);
    CHECK(loadLe<uint64_t>(b) == bits);
    // Big-endian is the reversed little-endian byte string.
    uint8_t r[8];
    for (int k = 0; k < 8; ++k) r[k] = b[7 - k];
    CHECK(loadBe<uint64_t>(r) == bits);
    const auto i32 = static_cast<int32_t>(bits);
    storeLe(i32, b);
    CHECK(loadLe<int32_t>(b) == i32);
  }
  for (const double v : {0.0, -0.0, std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::denorm_min(), -1e300}) {
    uint8_t b[8];
    storeLe(v, b);
    const double back = loadLe<double>(b);
    CHECK(back == v);
    CHECK(std::signbit(back) == std::signbit(v));
  }
  uint8_t b[4];
  storeLe(std::numeric_limits<float>::quiet_NaN(), b);
  CHECK(std::isnan(loadLe<float>(b)));
}

TEST_CASE("appendLe appends storeLe's bytes") {
  std::string out = "x";
  appendLe(&out, 1.0f);
  appendLe(&out, uint16_t{0x0102});
  CHECK(out == std::string("x\x00\x00\x80\x3F\x02\x01", 7));
}
