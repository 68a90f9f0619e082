#include "csqmi/information/beam_csqmi.hpp"

#include <cmath>
#include <limits>

#include "beam_support.hpp"
#include "csqmi/core/validate.hpp"

namespace csqmi::information {

void CsqmiOptions::validate() const {
  Validator v("CsqmiOptions");
  v.check(method == CsqmiMethod::kExact || method == CsqmiMethod::kBanded, "method",
          "must be kExact or kBanded");
  v.requirePositive(beta, "beta");
  v.requireNonNegative(early_stop_epsilon, "early_stop_epsilon");
  v.check(early_stop_epsilon < 0.25, "early_stop_epsilon", "must be below 0.25");
  v.check(repeat >= 1, "repeat", "must be >= 1");
  v.throwIfInvalid();
}

template <class Real>
BasicCsqmiResult<Real> beamCsqmi(const BasicBeamSample<Real>* cells, size_t count,
                                 const BeamParams& params, const CsqmiOptions& options) {
  thread_local detail::Support<Real> s;
  detail::buildSupport(cells, count, params, options.early_stop_epsilon, &s);
  const size_t m = s.mean.size();
  const Real* mu = s.mean.data();
  const Real* p = s.p.data();
  const Real* v = s.v.data();

  // Kernel K(d) = exp(-d^2 T / (4 sigma^2)): N(d; 2 sigma^2)^T without its normalisation, which
  // cancels (Charrow et al. 2015, eq. (8); Fig. 5 for the power T).
  const double sigma = params.sigma_m;
  const Real a = static_cast<Real>(options.repeat / (4.0 * sigma * sigma));
  // Eq. (10): drop pairs whose means differ by more than beta sqrt(2) sigma (sigma / sqrt(T)).
  const Real cut = options.method == CsqmiMethod::kExact
                       ? std::numeric_limits<Real>::infinity()
                       : static_cast<Real>(options.beta * std::sqrt(2.0) * sigma /
                                           std::sqrt(static_cast<double>(options.repeat)));

  // Diagonal terms (K = 1), then the upper triangle twice (the sums are symmetric in j, l).
  Real s2_diag = 0, s3_diag = 0, s2_off = 0, s3_off = 0;
  for (size_t j = 0; j < m; ++j) {
    s2_diag += p[j] * p[j];
    s3_diag += p[j] * v[j];
    const Real mj = mu[j];
    for (size_t l = j + 1; l < m; ++l) {
      const Real d = mu[l] - mj;  // >= 0: support is sorted
      if (d > cut) break;
      const Real k = std::exp(-a * d * d);
      s2_off += p[j] * p[l] * k;
      s3_off += (p[j] * v[l] + p[l] * v[j]) * k;
    }
  }
  const Real s2 = s2_diag + Real(2) * s2_off;  // sum_jl p_j p_l K_jl   (T2 / (N(0) G))
  const Real s3 = s3_diag + s3_off;            // sum_jl p_j v_l K_jl   (T3 / (N(0) G))
  // Eq. (8): log T1 + log T2 - 2 log T3 with G and N(0) cancelled.
  Real info = std::log(s2) - Real(2) * std::log(s3);
  if (!(info > Real(0))) info = 0;  // rounding of a known beam, or NaN-free clamp

  BasicCsqmiResult<Real> r;
  r.nats = info;
  r.cells_used = s.cells_used;
  r.support_size = m;
  r.stopped_early = s.stopped_early;
  if (s.stopped_early) {
    // Moving the tail's mass P (and weight V) to e_0 changes S2 by at most 4P and S3 by at most
    // 2P + 2V (all kernels are <= 1 and p, v each sum to 1); |d log x| <= |dx| / min(x, x').
    const double tp = s.tail_p, tv = s.tail_v;
    const double d2 = 4.0 * tp, d3 = 2.0 * tp + 2.0 * tv;
    const double b2 = s2 > d2 ? d2 / (s2 - d2) : std::numeric_limits<double>::infinity();
    const double b3 = s3 > d3 ? d3 / (s3 - d3) : std::numeric_limits<double>::infinity();
    r.error_bound_nats = static_cast<Real>(b2 + 2.0 * b3);
  }
  return r;
}

template BasicCsqmiResult<double> beamCsqmi<double>(const BeamSample*, size_t, const BeamParams&,
                                                    const CsqmiOptions&);
template BasicCsqmiResult<float> beamCsqmi<float>(const BeamSampleF*, size_t, const BeamParams&,
                                                  const CsqmiOptions&);

double beamCsqmi(const std::vector<BeamSample>& cells, const BeamParams& params,
                 const CsqmiOptions& options) {
  params.validate();
  options.validate();
  validateBeam(cells.data(), cells.size());
  return beamCsqmi<double>(cells.data(), cells.size(), params, options).nats;
}

}  // namespace csqmi::information
