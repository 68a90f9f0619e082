#pragma once
/// @file CSQMI between one beam and the map: Charrow et al. 2015, eq. (8)-(10).
///
/// Numerics (see docs/information.md). With q_i = o_i^2 + (1 - o_i)^2 and the global product
/// G = prod_i q_i, every term of eq. (8) carries G and the Gaussian normalisation N(0; 2 sigma^2):
///   T1 = N(0) G,  T2 = N(0) G sum_jl p_j p_l K_jl,  T3 = N(0) G sum_jl p_j v_l K_jl,
/// with K_jl = exp(-(mu_j - mu_l)^2 / (4 sigma^2)) and v_l = w_l / G the normalised weights of
/// eq. (9). Both cancel in log T1 + log T2 - 2 log T3, leaving
///   I_CS = log sum_jl p_j p_l K_jl - 2 log sum_jl p_j v_l K_jl.
/// v is built as a running product of ratios that are each <= 1:
///   v_k = prod_{i<k-1} ((1 - o_i)^2 / q_{i}) * o_{k-1}^2 / q_{k-1},  v_0 = prod_i (1 - o_i)^2 /
///   q_i,
/// so nothing under- or overflows for any beam length, in double or float; sum_k v_k = 1.
/// Events with equal means (all cells before z_min map to 0, all beyond z_max to z_max) are merged
/// first, which is exact because every sum is linear in p and in v of each event.
#include <cstddef>
#include <vector>

#include "csqmi/information/beam_model.hpp"

namespace csqmi::information {

/// Exact O(C^2) double sum (eq. 8) or the banded O(C) approximation (eq. 10).
enum class CsqmiMethod { kExact, kBanded };

/// Options of a single-beam CSQMI evaluation.
struct CsqmiOptions {
  CsqmiMethod method = CsqmiMethod::kBanded;
  /// Band of eq. (10): pairs of events whose means differ by more than beta * sqrt(2) * sigma
  /// are dropped (each dropped Gaussian factor is below exp(-beta^2 / 2) = 3.4e-4 at beta = 4;
  /// with 0.1 m cells and sigma 0.03 m the first dropped neighbour is 0.2 m away, factor 1.5e-5).
  double beta = 4.0;
  /// Early stop: the beam is cut at the first cell after which both the pass-through
  /// probability P = prod (1 - o_i) and the weight tail V = prod (1 - o_i)^2 / q_i are below
  /// epsilon; the rest of the beam is treated as known free. 0 disables (exact).
  /// A posteriori bound (CsqmiResult::error_bound_nats):
  ///   |dI| <= 4P / (S2 - 4P) + 2 (2P + 2V) / (S3 - 2P - 2V).
  double early_stop_epsilon = 0.0;
  /// T identical measurements of the beam (Fig. 5): each Gaussian factor N(.; 2 sigma^2) is
  /// raised to the power T, i.e. the kernel width becomes sigma / sqrt(T). >= 1.
  int repeat = 1;
  /// Throws InvalidArgument naming every bad field.
  void validate() const;
};

/// Result of a single-beam CSQMI evaluation.
template <class Real>
struct BasicCsqmiResult {
  Real nats = 0;            ///< CSQMI, clamped at >= 0.
  size_t cells_used = 0;    ///< Cells read before the end or the early stop.
  size_t support_size = 0;  ///< Distinct means after merging equal ones.
  bool stopped_early = false;
  Real error_bound_nats = 0;  ///< Bound on the early-stop error (0 when not stopped early).
};
using CsqmiResult = BasicCsqmiResult<double>;

/// CSQMI of one beam, computed in precision Real throughout (float or double). Cells must satisfy
/// validateBeam(); they are not re-checked here (hot path). Allocates nothing after the first call
/// on a thread (thread_local scratch); safe to call from many threads at once.
template <class Real>
[[nodiscard]] BasicCsqmiResult<Real> beamCsqmi(const BasicBeamSample<Real>* cells, size_t count,
                                               const BeamParams& params,
                                               const CsqmiOptions& options = {});

/// Convenience overload; validates the beam (throws InvalidArgument) and returns nats.
[[nodiscard]] double beamCsqmi(const std::vector<BeamSample>& cells, const BeamParams& params,
                               const CsqmiOptions& options = {});

}  // namespace csqmi::information
