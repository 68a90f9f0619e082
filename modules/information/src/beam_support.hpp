#pragma once
// Private: the merged event support of one beam, shared by CSQMI and MI.
#include <cstddef>
#include <vector>

#include "csqmi/information/beam_model.hpp"

namespace csqmi::information::detail {

/// Events of one beam sorted by mean (ascending), equal means merged. p = p(e), v = normalised
/// weights of eq. (9) divided by the global product (see beam_csqmi.hpp).
template <class Real>
struct Support {
  std::vector<Real> mean, p, v;
  size_t cells_used = 0;
  bool stopped_early = false;
  Real tail_p = 0, tail_v = 0;  // pass-through probability / weight at the early stop

  void clear() {
    mean.clear();
    p.clear();
    v.clear();
    cells_used = 0;
    stopped_early = false;
    tail_p = tail_v = 0;
  }
  void push(Real mu, Real pi, Real vi) {
    if (!mean.empty() && mean.back() == mu) {  // equal means: merging is exact
      p.back() += pi;
      v.back() += vi;
    } else {
      mean.push_back(mu);
      p.push_back(pi);
      v.push_back(vi);
    }
  }
};

/// Pass-through probability and weight below which the rest of a beam is dropped even without an
/// early stop: its effect on the result is below 1e-130 relative in double (1e-10 in float, far
/// under float rounding) by the early-stop bound, and it keeps subnormal numbers, which are ~100x
/// slower, out of the sums.
template <class Real>
constexpr Real kNegligibleTail = sizeof(Real) >= 8 ? Real(1e-150) : Real(1e-18);

/// Builds the support in one pass. Event order along the beam is e_1..e_C (means non-decreasing
/// because ranges are), then e_0 at z_max, which is >= every clamped mean (eq. 6), so the
/// support stays sorted. Stops at a certain hit (exact) or, when epsilon > 0, once the
/// pass-through probability and weight are both below epsilon (tail treated as known free).
template <class Real>
void buildSupport(const BasicBeamSample<Real>* cells, size_t n, const BeamParams& params,
                  double epsilon, Support<Real>* s) {
  s->clear();
  s->mean.reserve(n + 1);
  s->p.reserve(n + 1);
  s->v.reserve(n + 1);
  const Real z_min = static_cast<Real>(params.z_min_m);
  const Real z_max = static_cast<Real>(params.z_max_m);
  const Real eps = static_cast<Real>(epsilon);
  Real pass = 1, vpass = 1;
  // Memo of 1 / q for the last occupancy: map beams hold long runs of equal (clamped) values,
  // and the division is the slowest step of this loop.
  Real last_o = Real(0), last_inv_q = Real(1);
  size_t i = 0;
  for (; i < n; ++i) {
    const Real o = cells[i].occupancy;
    const Real f = Real(1) - o;
    const Real d = cells[i].range_m;
    const Real mu = d <= z_min ? Real(0) : (d >= z_max ? z_max : d);  // eq. (6)
    if (o != last_o) {
      last_o = o;
      last_inv_q = Real(1) / (o * o + f * f);  // q in [1/2, 1]
    }
    const Real inv_q = last_inv_q;
    s->push(mu, pass * o, vpass * (o * o * inv_q));  // eq. (7) and eq. (9) / G
    pass *= f;
    vpass *= f * f * inv_q;
    if (pass < kNegligibleTail<Real> && vpass < kNegligibleTail<Real>) {
      ++i;  // a certain hit (both exactly 0): later cells cannot matter; else a negligible tail
      break;
    }
    if (eps > Real(0) && pass < eps && vpass < eps) {
      ++i;
      s->stopped_early = i < n;
      break;
    }
  }
  s->cells_used = i;
  if (s->stopped_early) {
    s->tail_p = pass;
    s->tail_v = vpass;
  }
  s->push(z_max, pass, vpass);  // e_0: no hit, range z_max
}

}  // namespace csqmi::information::detail
