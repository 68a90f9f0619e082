#pragma once
/// @file Occupancy probabilities and the log-odds update (Charrow et al. 2015, eq. 1-2).
#include <algorithm>
#include <cmath>

namespace csqmi::mapping {

/// log(p / (1 - p)).
[[nodiscard]] inline double logOdds(double p) { return std::log(p / (1.0 - p)); }
/// Inverse of logOdds: 1 / (1 + exp(-l)).
[[nodiscard]] inline double probabilityFromLogOdds(double l) { return 1.0 / (1.0 + std::exp(-l)); }

namespace detail {
/// p(l) = 1 / (1 + exp(-l)) at l = i / 256 for i = 0 .. 16 * 256 (16 KiB of float), then two
/// entries 1 (the limit): |l| in [16, 16 + 1/256) interpolates between p(16) and 1, larger |l|
/// reads 1; p(l) is within 1.2e-7 of 1 there.
struct LogisticTable {
  static constexpr int kPerUnit = 256;
  static constexpr float kMax = 16.0f;
  static constexpr int kLast = 16 * kPerUnit;  ///< index of l = 16
  float p[kLast + 3];
  LogisticTable() {
    for (int i = 0; i <= kLast; ++i) {
      p[i] = static_cast<float>(probabilityFromLogOdds(static_cast<double>(i) / kPerUnit));
    }
    p[kLast + 1] = p[kLast + 2] = 1.0f;
  }
};
/// Built once per program at static initialisation (4097 exp calls). An inline variable: it is
/// initialised before any static object of a translation unit that includes this header later.
inline const LogisticTable kLogisticTable;
}  // namespace detail

/// probabilityFromLogOdds in float for the hot query paths: within 1e-6 (measured: 2.4e-7) of
/// the double result at every float log-odds value in [-10, 10] (tests/mapping/
/// test_occupancy_fast.cpp checks each of them) and beyond; exactly 0.5 at 0, 1 at +inf, 0 at
/// -inf, NaN for NaN. A table with linear interpolation (step 1/256: chord error <= h^2 / 8 *
/// max |p''| = 1.8e-7) over |l| < 16, and p(-l) = 1 - p(l): a dozen instructions and no call, so
/// a random map query stays about one memory lookup (OccupancyMap::probability uses it;
/// bench/mapping/bench_queries.cpp times it against findLogOdds).
[[nodiscard]] inline float probabilityFromLogOddsF(float l) {
  using detail::LogisticTable;
  const float a = std::fabs(l);
  // |l| >= 16 + 1/256 (infinities included) reads the two 1 entries; so does NaN (std::min
  // returns its first argument when the comparison is false), restored below. No branch.
  const float x =
      std::min(static_cast<float>(LogisticTable::kLast + 1), a * LogisticTable::kPerUnit);
  const int i = static_cast<int>(x);
  const float* t = detail::kLogisticTable.p + i;
  const float q = t[0] + (x - static_cast<float>(i)) * (t[1] - t[0]);
  // p(l) = q for l >= 0 and 1 - q for l < 0, as 0.5 +- (q - 0.5): q - 0.5 is exact (q >= 0.5),
  // and so are both sums, so this is bit for bit q or 1 - q, without a compare and blend.
  const float p = 0.5f + std::copysign(q - 0.5f, l);
  return l == l ? p : l;
}

/// Shannon entropy of a binary cell in bits: -p log2 p - (1-p) log2 (1-p); 0 at p <= 0 or p >= 1,
/// NaN for a NaN p (it used to be 0 bits, the entropy of a certain cell).
[[nodiscard]] inline double cellEntropyBits(double p) {
  if (p <= 0.0 || p >= 1.0) return 0.0;
  return -(p * std::log2(p) + (1.0 - p) * std::log2(1.0 - p));
}

/// Inverse sensor model and clamping. Defaults are OctoMap's (hit 0.7, miss 0.4,
/// clamp 0.1192 / 0.971, occupied above 0.5). The update of eq. (2) adds logOdds(prob_hit) for a
/// hit and logOdds(prob_miss) for a pass-through, then clamps to [clamp_min, clamp_max].
struct OccupancyParams {
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double clamp_min = 0.1192;
  double clamp_max = 0.971;
  double occupied_threshold = 0.5;

  /// Throws InvalidArgument naming every bad field: probabilities must lie in (0, 1),
  /// prob_hit > 0.5 > prob_miss, clamp_min < occupied_threshold < clamp_max.
  void validate() const;
};

/// The same parameters in log-odds, as float for the voxel payload.
struct LogOddsParams {
  float hit, miss, min, max, occupied;
  explicit LogOddsParams(const OccupancyParams& p)
      : hit(static_cast<float>(logOdds(p.prob_hit))),
        miss(static_cast<float>(logOdds(p.prob_miss))),
        min(static_cast<float>(logOdds(p.clamp_min))),
        max(static_cast<float>(logOdds(p.clamp_max))),
        occupied(static_cast<float>(logOdds(p.occupied_threshold))) {}
};

/// State of a cell. Unknown cells are not stored.
enum class CellState : unsigned char { kUnknown = 0, kFree = 1, kOccupied = 2 };

}  // namespace csqmi::mapping
