#include "csqmi/information/beam_csqmi.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "beam_support.hpp"
#include "csqmi/core/validate.hpp"

namespace csqmi::information {

namespace detail {
/// exp(x) for x <= 0, relative error below 1e-8 (double) / float rounding (float): Cody-Waite
/// reduction x = n ln 2 + r, |r| <= ln 2 / 2, and a degree-7 Taylor polynomial for e^r (remainder
/// < 0.347^8 / 8! = 5.6e-9). About twice as fast as std::exp in the band loop of eq. (10).
template <class Real>
inline Real expNonPositive(Real x) {
  if (x < Real(-700)) return Real(0);
  const double xd = static_cast<double>(x);
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  const double n = (xd * 1.4426950408889634 + kRound) - kRound;
  const double r = xd - n * 0.6931471805599453;
  double p = 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  // 2^n from its bits; n >= -1010 here, so the result stays normal.
  const uint64_t bits = static_cast<uint64_t>(static_cast<int64_t>(n) + 1023) << 52;
  double two_n;
  std::memcpy(&two_n, &bits, sizeof two_n);
  return static_cast<Real>(p * two_n);
}
}  // namespace detail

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

namespace {
template <class Real>
[[gnu::noinline]] detail::Support<Real>& threadSupport() {
  thread_local detail::Support<Real> support;
  return support;
}
}  // namespace

template <class Real>
BasicCsqmiResult<Real> beamCsqmi(const BasicBeamSample<Real>* cells, size_t count,
                                 const BeamParams& params, const CsqmiOptions& options) {
  detail::Support<Real>& s = threadSupport<Real>();  // one TLS lookup per call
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
  // Exact: std::exp; banded: the polynomial exp (relative error < 1e-8, far below the band's).
  Real s2_diag = 0, s3_diag = 0, s2_off = 0, s3_off = 0;
  auto sums = [&](auto kernel_exp) {
    for (size_t j = 0; j < m; ++j) {
      s2_diag += p[j] * p[j];
      s3_diag += p[j] * v[j];
      const Real mj = mu[j];
      for (size_t l = j + 1; l < m; ++l) {
        const Real d = mu[l] - mj;  // >= 0: support is sorted
        if (d > cut) break;
        const Real k = kernel_exp(-a * d * d);
        s2_off += p[j] * p[l] * k;
        s3_off += (p[j] * v[l] + p[l] * v[j]) * k;
      }
    }
  };
  if (options.method == CsqmiMethod::kExact) {
    sums([](Real x) { return std::exp(x); });
  } else {
    sums([](Real x) { return detail::expNonPositive(x); });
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
