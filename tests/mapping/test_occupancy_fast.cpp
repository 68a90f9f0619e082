// probabilityFromLogOddsF (float, inline, a table) against the double logistic 1 / (1 + exp(-l))
// at EVERY float in [-10, 10]: 2.2e9 values, checked block by block, plus its ends and limits.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "csqmi/mapping/occupancy.hpp"

using csqmi::mapping::logOdds;
using csqmi::mapping::LogOddsParams;
using csqmi::mapping::OccupancyParams;
using csqmi::mapping::probabilityFromLogOdds;
using csqmi::mapping::probabilityFromLogOddsF;

namespace {

constexpr double kTolerance = 1e-6;
constexpr uint32_t kBlock = 4096;  // floats per block; blocks are aligned, so never cross a binade
// The Release build sweeps every float (about 5 s of CPU). Under ASan/UBSan the loops do not
// vectorise and each table read is instrumented (~30 s), which checks nothing the Release sweep
// does not: sanitizer builds sweep every 16th block (still every binade, 128 blocks each).
#if defined(__SANITIZE_ADDRESS__)
constexpr uint32_t kBlockStride = 16;
#else
constexpr uint32_t kBlockStride = 1;
#endif

// Every float the sweeps cover, exhaustive or not.
void checkCount(uint64_t swept, uint64_t all_floats) {
  if (kBlockStride == 1) {
    CHECK(swept == all_floats);
  } else {
    CHECK(swept * kBlockStride + 2 * kBlockStride * kBlock >= all_floats);
  }
}

float fromBits(uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}
uint32_t toBits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

struct Sweep {
  uint64_t floats = 0, bad = 0;
  double first_bad = 0.0;
};

// Every float whose magnitude has a bit pattern in [min_mag_bits, max_mag_bits], both signs;
// min_mag_bits is a multiple of kBlock.
//
// The oracle is the double logistic, evaluated per block of 4096 consecutive floats: inside an
// aligned block the floats are m0 + k h (h the block's spacing, a power of two, so k h is exact)
// and exp(-l) = exp(-l0) exp(-+k h), both factors from std::exp, so E_k is exp(-l) to a few ulp
// of double, and at k = 0 the reference is exactly probabilityFromLogOdds(l0).
// |f - 1 / (1 + E)| <= tol is tested as excess = |f (1 + E) - 1| - tol (1 + E) < 0, read from
// the sign bit: no division, no branch, so the oracle loop vectorises, and a NaN f gives
// excess = +NaN (fabs clears the sign), which counts as out of tolerance.
// Returns the number of floats of the block out of tolerance; fills out[].
uint64_t sweepBlock(const float* __restrict in, double e0, const double* __restrict w,
                    float* __restrict out) {
  for (uint32_t k = 0; k < kBlock; ++k) out[k] = probabilityFromLogOddsF(in[k]);
  uint64_t within = 0;
  for (uint32_t k = 0; k < kBlock; ++k) {
    const double one_plus_e = 1.0 + e0 * w[k];
    const double excess =
        std::fabs(static_cast<double>(out[k]) * one_plus_e - 1.0) - kTolerance * one_plus_e;
    uint64_t bits;
    std::memcpy(&bits, &excess, sizeof bits);
    within += bits >> 63;
  }
  return kBlock - within;
}

Sweep sweepAllFloats(uint32_t min_mag_bits, uint32_t max_mag_bits) {
  Sweep s;
  std::vector<float> in(kBlock), out(kBlock);
  std::vector<double> w_neg(kBlock), w_pos(kBlock);
  int table_exponent = -1;
  for (uint32_t start = min_mag_bits; start <= max_mag_bits; start += kBlock * kBlockStride) {
    // Spacing of the floats in this block: 2^(e - 150) for biased exponent e (subnormals: e = 1).
    const int e = std::max(1, static_cast<int>(start >> 23));
    if (e != table_exponent) {
      const double h = std::ldexp(1.0, e - 150);
      for (uint32_t k = 0; k < kBlock; ++k) {
        w_neg[k] = std::exp(-static_cast<double>(k) * h);
        w_pos[k] = std::exp(static_cast<double>(k) * h);
      }
      table_exponent = e;
    }
    const uint32_t count = std::min<uint32_t>(kBlock, max_mag_bits - start + 1);
    for (uint32_t sign = 0; sign < 2; ++sign) {
      const uint32_t sign_bit = sign ? 0x80000000u : 0u;
      for (uint32_t k = 0; k < kBlock; ++k) in[k] = fromBits((start + k) | sign_bit);
      const double l0 = static_cast<double>(in[0]);
      // l = +-(m0 + k h): exp(-l) = exp(-l0) * exp(-+k h).
      const double* w = sign ? w_pos.data() : w_neg.data();
      uint64_t bad = sweepBlock(in.data(), std::exp(-l0), w, out.data());
      // The block's anchor, against the library's own double function.
      bad += !(std::fabs(out[0] - probabilityFromLogOdds(l0)) <= kTolerance);
      if (bad > 0) {
        // Slow path, only for a failing block: which floats (the tail past the range excluded)?
        for (uint32_t k = 0; k < count; ++k) {
          const double p = 1.0 / (1.0 + std::exp(-l0) * w[k]);
          if (!(std::fabs(out[k] - p) <= kTolerance) ||
              !(std::fabs(out[k] - probabilityFromLogOdds(in[k])) <= kTolerance)) {
            if (s.bad == 0) s.first_bad = in[k];
            ++s.bad;
          }
        }
      }
      s.floats += count;
    }
  }
  return s;
}

}  // namespace

TEST_CASE("the block oracle is the double logistic", "[occupancy][fast]") {
  // exp(-l0) exp(-k h) against std::exp(-l) itself, at a few blocks of different binades.
  for (const float l0 : {1.0f, 0.0078125f, 3.0f, 8.0f}) {
    const uint32_t b0 = toBits(l0);
    const double h = std::ldexp(1.0, static_cast<int>(b0 >> 23) - 150);
    for (uint32_t k : {1u, 17u, 1000u, kBlock - 1}) {
      for (const double sign : {1.0, -1.0}) {
        const double l = sign * static_cast<double>(fromBits(b0 + k));
        const double via_blocks = 1.0 / (1.0 + std::exp(-sign * l0) * std::exp(-sign * k * h));
        CHECK(via_blocks == Approx(probabilityFromLogOdds(l)).epsilon(1e-14));
      }
    }
  }
}

// The sweep of [-10, 10] is split at 2^-30 into two test cases: 5.8e8 floats above, 1.6e9
// below (all the tiny and subnormal ones), each a few seconds.
constexpr uint32_t kTinyBits = 0x30800000u;  // 2^-30

TEST_CASE("probabilityFromLogOddsF is within 1e-6 of the double one at every 2^-30 <= |l| <= 10",
          "[occupancy][fast]") {
  // The default clamping range (OctoMap's 0.1192 / 0.971: [-1.99, 3.51]) lies inside.
  const LogOddsParams lo{OccupancyParams{}};
  REQUIRE(lo.min >= -10.0f);
  REQUIRE(lo.max <= 10.0f);
  const Sweep s = sweepAllFloats(kTinyBits, toBits(10.0f));
  INFO("first float out of tolerance: " << s.first_bad);
  checkCount(s.floats, 2 * (uint64_t{toBits(10.0f)} - kTinyBits + 1));
  CHECK(s.bad == 0);
}

// Near 0 the oracle is a bound instead of exp: the logistic's slope is at most 1/4, so
// |p(l) - 1/2| <= |l| / 4 and |f - 1/2| <= tol - |l| / 4 implies |f - p(l)| <= tol. In float
// (exact enough here: 1/2 and |l| / 4 are exact, tol - |l| / 4 rounds by less than 1e-13).
uint64_t sweepTinyBlock(const float* __restrict in, float* __restrict out) {
  for (uint32_t k = 0; k < kBlock; ++k) out[k] = probabilityFromLogOddsF(in[k]);
  uint32_t within = 0;
  for (uint32_t k = 0; k < kBlock; ++k) {
    const float excess =
        std::fabs(out[k] - 0.5f) - (static_cast<float>(kTolerance) - 0.25f * std::fabs(in[k]));
    uint32_t bits;
    std::memcpy(&bits, &excess, sizeof bits);
    within += bits >> 31;  // sign bit: excess < 0; a NaN f gives +NaN
  }
  return kBlock - within;
}

TEST_CASE("probabilityFromLogOddsF is within 1e-6 of the double one at every |l| < 2^-30",
          "[occupancy][fast]") {
  std::vector<float> in(kBlock), out(kBlock);
  uint64_t floats = 0, bad = 0;
  for (uint32_t start = 0; start < kTinyBits; start += kBlock * kBlockStride) {
    for (const uint32_t sign_bit : {0u, 0x80000000u}) {
      for (uint32_t k = 0; k < kBlock; ++k) in[k] = fromBits((start + k) | sign_bit);
      bad += sweepTinyBlock(in.data(), out.data());
      floats += kBlock;
    }
  }
  checkCount(floats, 2 * uint64_t{kTinyBits});  // subnormals, -0 and +0 included
  CHECK(bad == 0);
  // The bound is the double logistic's: spot checks across the range.
  for (const float l : {0x1p-31f, -0x1p-40f, 0x1p-100f, -0x1p-126f, 0x1p-149f}) {
    CHECK(std::fabs(probabilityFromLogOdds(l) - 0.5) <= 0.25 * std::fabs(l));
    CHECK(std::fabs(probabilityFromLogOddsF(l) - probabilityFromLogOdds(l)) <= kTolerance);
  }
}

TEST_CASE("probabilityFromLogOddsF at the clamping limits of the default and a wide clamping",
          "[occupancy][fast]") {
  OccupancyParams wide;
  wide.clamp_min = 1.0 / (1.0 + std::exp(10.0));
  wide.clamp_max = 1.0 / (1.0 + std::exp(-10.0));
  for (const OccupancyParams& p : {OccupancyParams{}, wide}) {
    const LogOddsParams lo(p);
    for (const float l : {lo.min, lo.max, lo.hit, lo.miss, lo.occupied, lo.min + lo.hit}) {
      CHECK(std::fabs(probabilityFromLogOddsF(l) - probabilityFromLogOdds(l)) <= kTolerance);
    }
    // The stored limits map back to the configured probabilities.
    CHECK(std::fabs(probabilityFromLogOddsF(lo.min) - p.clamp_min) <= 1e-6);
    CHECK(std::fabs(probabilityFromLogOddsF(lo.max) - p.clamp_max) <= 1e-6);
  }
  CHECK(probabilityFromLogOddsF(0.0f) == 0.5f);
  CHECK(probabilityFromLogOddsF(-0.0f) == 0.5f);
  CHECK(probabilityFromLogOddsF(static_cast<float>(logOdds(0.7))) == Approx(0.7).margin(1e-6));
}

TEST_CASE("probabilityFromLogOddsF beyond any clamping: large values and infinities and NaN",
          "[occupancy][fast]") {
  const float inf = std::numeric_limits<float>::infinity();
  CHECK(probabilityFromLogOddsF(inf) == 1.0f);
  CHECK(probabilityFromLogOddsF(-inf) == 0.0f);
  CHECK(probabilityFromLogOddsF(std::numeric_limits<float>::max()) == 1.0f);
  CHECK(probabilityFromLogOddsF(-std::numeric_limits<float>::max()) == 0.0f);
  // Around the end of the table (|l| = 16) on both sides.
  for (const float l : {15.99f, std::nextafter(16.0f, 0.0f), 16.0f, 16.01f, 40.0f, 88.0f, 100.0f}) {
    CHECK(std::fabs(probabilityFromLogOddsF(l) - probabilityFromLogOdds(l)) <= kTolerance);
    CHECK(std::fabs(probabilityFromLogOddsF(-l) - probabilityFromLogOdds(-l)) <= kTolerance);
  }
  CHECK(std::isnan(probabilityFromLogOddsF(std::numeric_limits<float>::quiet_NaN())));
  CHECK(std::isnan(probabilityFromLogOddsF(-std::numeric_limits<float>::quiet_NaN())));
  // Every 64th float from 10 to 1e6 in magnitude (past the float exp range, 4.4e6 values): within
  // tolerance, in [0, 1], and 1 - p(l) = p(-l) within tolerance.
  uint64_t bad = 0, checked = 0;
  for (uint32_t b = toBits(10.0f); b <= toBits(1e6f); b += 64) {
    for (const float l : {fromBits(b), -fromBits(b)}) {
      const float f = probabilityFromLogOddsF(l);
      bad +=
          !(std::fabs(f - probabilityFromLogOdds(l)) <= kTolerance) || !(f >= 0.0f) || !(f <= 1.0f);
      ++checked;
    }
    bad += !(std::fabs(1.0f - probabilityFromLogOddsF(fromBits(b)) -
                       probabilityFromLogOddsF(-fromBits(b))) <= kTolerance);
  }
  CHECK(checked > 1000000);
  CHECK(bad == 0);
}
