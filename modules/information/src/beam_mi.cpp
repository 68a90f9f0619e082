#include "csqmi/information/beam_mi.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "beam_support.hpp"
#include "csqmi/core/validate.hpp"
#include "csqmi/internal/constants.hpp"

namespace csqmi::information {

void MiOptions::validate() const {
  Validator v("MiOptions");
  v.check(method == MiMethod::kExact || method == MiMethod::kBanded, "method",
          "must be kExact or kBanded");
  v.requirePositive(nodes_per_sigma, "nodes_per_sigma");
  // The rule converges geometrically (4 nodes per sigma: ~1e-10); more than 1000 only costs time
  // (1e12 meant ~1e14 nodes for one beam: a hang).
  v.check(!(nodes_per_sigma > 1000.0), "nodes_per_sigma", "must be at most 1000");
  v.check(!(band_sigmas <= 0.0) && band_sigmas == band_sigmas, "band_sigmas",
          "must be positive (infinity allowed)");
  v.throwIfInvalid();
}

void FsmiOptions::validate() const {
  Validator v("FsmiOptions");
  v.check(std::isfinite(delta_occ) && delta_occ > 1.0, "delta_occ", "must be finite and > 1");
  v.check(std::isfinite(delta_emp) && delta_emp > 0.0 && delta_emp < 1.0, "delta_emp",
          "must lie in (0, 1)");
  v.check(!(band_sigmas <= 0.0) && band_sigmas == band_sigmas, "band_sigmas",
          "must be positive (infinity allowed)");
  v.requirePositive(single_cell_width_m, "single_cell_width_m");
  v.throwIfInvalid();
}

namespace {
// Per-thread scratch behind one non-inlined TLS lookup per call.
[[gnu::noinline]] detail::Support<double>& threadMiSupport() {
  thread_local detail::Support<double> support;
  return support;
}
struct FsmiScratch {
  std::vector<double> bound, gain, pe, mean;
};
[[gnu::noinline]] FsmiScratch& threadFsmiScratch() {
  thread_local FsmiScratch scratch;
  return scratch;
}
}  // namespace

double beamMi(const BeamSample* cells, size_t count, const BeamParams& params,
              const MiOptions& options) {
  detail::Support<double>& s = threadMiSupport();  // one TLS lookup per call
  detail::buildSupport(cells, count, params, 0.0, &s);
  const size_t m = s.mean.size();
  const double* mu = s.mean.data();
  const double* p = s.p.data();
  const double sigma = params.sigma_m;
  const double inv_2s2 = 1.0 / (2.0 * sigma * sigma);
  const double h = sigma / options.nodes_per_sigma;
  const double margin = 8.0 * sigma;
  const double z_lo = mu[0] - margin;
  const double z_hi = mu[m - 1] + margin;
  const bool banded = options.method == MiMethod::kBanded;
  const double band = options.band_sigmas * sigma;

  // g(z) = sum_k p_k exp(-(z - mu_k)^2 / (2 sigma^2)); p(z) = c g(z), c = 1 / (sqrt(2 pi) sigma).
  // Trapezoidal rule (the integrand vanishes at both ends): sum_g = sum g, sum_glg = sum g ln g.
  double sum_g = 0.0, sum_glg = 0.0;
  const long nodes = static_cast<long>(std::ceil((z_hi - z_lo) / h));
  size_t lo = 0, hi = 0;  // banded window [lo, hi) of components within `band` of z
  for (long i = 0; i <= nodes; ++i) {
    const double z = z_lo + static_cast<double>(i) * h;
    double g = 0.0;
    if (banded) {
      while (lo < m && mu[lo] < z - band) ++lo;
      if (hi < lo) hi = lo;
      while (hi < m && mu[hi] <= z + band) ++hi;
      if (lo == hi) {  // no component near z: jump to the first node that sees the next one
        if (lo == m) break;
        const long next = static_cast<long>(std::ceil((mu[lo] - band - z_lo) / h));
        if (next > i) i = next - 1;
        continue;
      }
      for (size_t k = lo; k < hi; ++k) {
        const double d = z - mu[k];
        g += p[k] * std::exp(-d * d * inv_2s2);
      }
    } else {
      for (size_t k = 0; k < m; ++k) {
        const double d = z - mu[k];
        g += p[k] * std::exp(-d * d * inv_2s2);
      }
    }
    if (g > 0.0) {
      sum_g += g;
      sum_glg += g * std::log(g);
    }
  }
  // H[z] = -h sum c g (ln c + ln g); H[z|m] = 0.5 ln(2 pi e sigma^2) = -ln c + 0.5 (eq. 5).
  const double c = 1.0 / (std::sqrt(2.0 * internal::kPi) * sigma);
  const double ln_c = std::log(c);
  const double mass = h * c * sum_g;  // ~1 (quadrature of a normalised mixture)
  const double h_z = -h * c * sum_glg - mass * ln_c;
  const double info = h_z + ln_c - 0.5;
  return info > 0.0 ? info : 0.0;
}

double beamMi(const std::vector<BeamSample>& cells, const BeamParams& params,
              const MiOptions& options) {
  params.validate();
  options.validate();
  validateBeam(cells.data(), cells.size());
  return beamMi(cells.data(), cells.size(), params, options);
}

double fsmiCellGain(double delta, double o) {
  // Zhang et al. 2019: f(delta, r) = log((r+1)/(r+1/delta)) - log(delta)/(r delta + 1) with
  // r = o / (1 - o); rewritten with a = 1 - o + o delta so that o = 0 and o = 1 stay finite.
  const double a = 1.0 - o + o * delta;
  return -std::log(a) + o * delta * std::log(delta) / a;
}

namespace {
/// Standard normal CDF.
inline double phi(double x) { return 0.5 * std::erfc(-x * M_SQRT1_2); }
}  // namespace

double beamFsmi(const BeamSample* cells, size_t n, const BeamParams& params,
                const FsmiOptions& options) {
  if (n == 0) return 0.0;
  FsmiScratch& scratch = threadFsmiScratch();
  std::vector<double>& bound = scratch.bound;
  std::vector<double>& gain = scratch.gain;
  std::vector<double>& pe = scratch.pe;
  std::vector<double>& mean = scratch.mean;
  bound.resize(n + 1);
  gain.resize(n + 1);
  pe.resize(n + 1);
  mean.resize(n + 1);
  // Cell k (1-based) spans [bound[k-1], bound[k]).
  if (n == 1) {
    bound[0] = cells[0].range_m - 0.5 * options.single_cell_width_m;
    bound[1] = cells[0].range_m + 0.5 * options.single_cell_width_m;
  } else {
    for (size_t k = 1; k < n; ++k) bound[k] = 0.5 * (cells[k - 1].range_m + cells[k].range_m);
    bound[0] = cells[0].range_m - 0.5 * (cells[1].range_m - cells[0].range_m);
    bound[n] = cells[n - 1].range_m + 0.5 * (cells[n - 1].range_m - cells[n - 2].range_m);
  }
  // C_k and p(e_k), event indexing of beam_model.hpp (k = cell + 1; 0 = no hit).
  double emp = 0.0, pass = 1.0;
  for (size_t i = 0; i < n; ++i) {
    const double o = cells[i].occupancy;
    const size_t k = eventOfCell(i);
    gain[k] = emp + fsmiCellGain(options.delta_occ, o);
    pe[k] = pass * o;
    mean[k] = clampedMean(cells[i].range_m, params);
    emp += fsmiCellGain(options.delta_emp, o);
    pass *= 1.0 - o;
  }
  gain[kNoHitEvent] = emp;
  pe[kNoHitEvent] = pass;
  mean[kNoHitEvent] = params.z_max_m;

  if (options.uniform) {  // G = identity
    double info = 0.0;
    for (size_t k = 0; k <= n; ++k) info += pe[k] * gain[k];
    return std::max(info, 0.0);
  }
  const double sigma = params.sigma_m;
  const double band = options.band_sigmas * sigma;
  double info = 0.0;
  // Expected gain of event j: sum over reading buckets (below bound[0]: 0; cell k; beyond
  // bound[n]: max-range reading, gain C_0).
  auto eventGain = [&](double mu_j) {
    const double lo_z = mu_j - band, hi_z = mu_j + band;
    // First cell whose upper bound exceeds lo_z.
    size_t k = static_cast<size_t>(std::upper_bound(bound.begin(), bound.begin() + n + 1, lo_z) -
                                   bound.begin());
    if (k == 0) k = 1;
    double acc = 0.0;
    double cdf_lo = phi((bound[k - 1] - mu_j) / sigma);
    for (; k <= n && bound[k - 1] < hi_z; ++k) {
      const double cdf_hi = phi((bound[k] - mu_j) / sigma);
      acc += (cdf_hi - cdf_lo) * gain[k];
      cdf_lo = cdf_hi;
    }
    acc += (1.0 - phi((bound[n] - mu_j) / sigma)) * gain[kNoHitEvent];
    return acc;
  };
  for (size_t j = 0; j <= n; ++j) {
    if (pe[j] > 0.0) info += pe[j] * eventGain(mean[j]);
  }
  return std::max(info, 0.0);
}

double beamFsmi(const std::vector<BeamSample>& cells, const BeamParams& params,
                const FsmiOptions& options) {
  params.validate();
  options.validate();
  validateBeam(cells.data(), cells.size());
  return beamFsmi(cells.data(), cells.size(), params, options);
}

}  // namespace csqmi::information
