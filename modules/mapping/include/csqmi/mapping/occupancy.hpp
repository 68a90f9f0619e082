#pragma once
/// @file Occupancy probabilities and the log-odds update (Charrow et al. 2015, eq. 1-2).
#include <cmath>

namespace csqmi::mapping {

/// log(p / (1 - p)).
[[nodiscard]] inline double logOdds(double p) { return std::log(p / (1.0 - p)); }
/// Inverse of logOdds: 1 / (1 + exp(-l)).
[[nodiscard]] inline double probabilityFromLogOdds(double l) { return 1.0 / (1.0 + std::exp(-l)); }

/// Shannon entropy of a binary cell in bits: -p log2 p - (1-p) log2 (1-p); 0 at p = 0 or 1.
[[nodiscard]] inline double cellEntropyBits(double p) {
  if (!(p > 0.0) || !(p < 1.0)) return 0.0;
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
