#pragma once
/// @file Shannon mutual information between one beam and the map: Charrow et al. 2015, eq. (5),
/// by numerical integration (the paper's baseline), and FSMI (Zhang, Henderson, Karaman, Sze,
/// "FSMI: Fast computation of Shannon mutual information for information-theoretic mapping",
/// ICRA 2019) as a modern comparator.
#include <cstddef>
#include <vector>

#include "csqmi/information/beam_model.hpp"

namespace csqmi::information {

/// Exact: every mixture component at every quadrature node (O(C^2)). Banded: only components
/// within band_sigmas of the node, and nodes where no component is that close are skipped (O(C)).
enum class MiMethod { kExact, kBanded };

/// Options of the numerical Shannon MI.
struct MiOptions {
  MiMethod method = MiMethod::kBanded;
  /// Quadrature nodes per sigma (trapezoidal rule on [min mu - 8 sigma, max mu + 8 sigma]).
  /// The integrand is smooth on the scale sigma, so the rule converges geometrically: against a
  /// brute-force Simpson oracle, 1 node per sigma is within ~1e-4 relative, 2 within ~1e-6,
  /// 4 within ~1e-10. In (0, 1000].
  double nodes_per_sigma = 4.0;
  /// Components farther than this many sigma from a node are ignored in the banded method
  /// (density factor below exp(-band_sigmas^2 / 2) = 1.5e-8 at 6).
  double band_sigmas = 6.0;
  /// Throws InvalidArgument naming every bad field.
  void validate() const;
};

/// I[z; m] = H[z] - H[z | m] (eq. 5). p(z) is the Gaussian mixture of eq. (7); every event has the
/// same sigma, so H[z | m] = 0.5 log(2 pi e sigma^2) exactly and only H[z] is integrated.
/// Nats, clamped at >= 0. Thread-safe (thread_local scratch).
[[nodiscard]] double beamMi(const BeamSample* cells, size_t count, const BeamParams& params,
                            const MiOptions& options = {});
/// Convenience overload; validates the beam (throws InvalidArgument).
[[nodiscard]] double beamMi(const std::vector<BeamSample>& cells, const BeamParams& params,
                            const MiOptions& options = {});

/// Options of FSMI. Odds convention (checked against the FSMI paper and sportdeath/range_mi,
/// test/profile_grid_fsmi.cpp): r = o / (1 - o) (occupied over free); a reading that ends in a
/// cell multiplies its odds by delta_occ > 1, a reading that passes a cell by delta_emp < 1.
/// Defaults are OctoMap's inverse sensor model: hit 0.7 -> 0.7 / 0.3, miss 0.4 -> 0.4 / 0.6.
struct FsmiOptions {
  double delta_occ = 0.7 / 0.3;
  double delta_emp = 0.4 / 0.6;
  /// G_kj is truncated to cells within band_sigmas of mu_j.
  double band_sigmas = 6.0;
  /// "Uniform FSMI": G = identity (the reading always ends in the hit cell), O(C).
  bool uniform = false;
  /// Width used for a single-cell beam, whose bounds cannot be taken from neighbours.
  double single_cell_width_m = 0.1;
  /// Throws InvalidArgument naming every bad field.
  void validate() const;
};

/// FSMI: I = sum_j p(e_j) sum_k C_k G_kj (Zhang et al. 2019, Theorem 1), where
///   C_k = f(delta_occ, r_k) + sum_{i<k} f(delta_emp, r_i)      (reading ends in cell k),
///   C_0 = sum_i f(delta_emp, r_i)                             (max-range reading: all free),
///   f(delta, r) = log((r + 1) / (r + 1/delta)) - log(delta) / (r delta + 1)
///              = KL(cell posterior after the odds update || prior),
///   G_kj = Phi((u_k - mu_j) / sigma) - Phi((l_k - mu_j) / sigma),
/// mu_j the clamped mean of eq. (6) (mu_0 = z_max). Cell k spans [l_k, u_k) with bounds halfway
/// between consecutive ranges (the first and last cell extended by half their neighbour gap);
/// readings at or beyond the last bound count as max-range readings, readings before the first
/// bound carry no information. Nats; thread-safe.
[[nodiscard]] double beamFsmi(const BeamSample* cells, size_t count, const BeamParams& params,
                              const FsmiOptions& options = {});
/// Convenience overload; validates the beam (throws InvalidArgument).
[[nodiscard]] double beamFsmi(const std::vector<BeamSample>& cells, const BeamParams& params,
                              const FsmiOptions& options = {});

/// f(delta, r) of FSMI written in the occupancy o = r / (1 + r), finite for o in [0, 1]:
/// -log(1 - o + o delta) + o delta log(delta) / (1 - o + o delta).
[[nodiscard]] double fsmiCellGain(double delta, double occupancy);

}  // namespace csqmi::information
