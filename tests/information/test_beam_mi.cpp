// Shannon MI of a beam (Charrow et al. 2015, eq. (5)) and FSMI (Zhang et al. 2019).
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "csqmi/information/beam_mi.hpp"
#include "oracles.hpp"

using namespace csqmi::information;

namespace {
MiOptions miExact() {
  MiOptions o;
  o.method = MiMethod::kExact;
  return o;
}
/// Entropy of the first-hit event distribution (nats).
double eventEntropy(const std::vector<BeamSample>& b) {
  double pass = 1.0, h = 0.0;
  for (const auto& c : b) {
    const double p = pass * c.occupancy;
    if (p > 0.0) h -= p * std::log(p);
    pass *= 1.0 - c.occupancy;
  }
  if (pass > 0.0) h -= pass * std::log(pass);
  return h;
}
}  // namespace

TEST_CASE("MI of one unknown cell tends to ln 2 as sigma shrinks, known cells give 0",
          "[information][mi]") {
  BeamParams p;
  double prev_err = 1.0;
  for (double sigma : {0.2, 0.1, 0.05, 0.01}) {
    p.sigma_m = sigma;
    const double v = beamMi({{2.0, 0.5}}, p, miExact());
    const double err = std::abs(v - std::log(2.0));
    CHECK(err <= prev_err + 1e-12);
    prev_err = err;
  }
  CHECK(prev_err < 1e-7);
  p.sigma_m = 0.03;
  CHECK(beamMi({{1.0, 0.0}, {1.1, 1.0}, {1.2, 0.5}}, p, miExact()) == Approx(0.0).margin(1e-9));
  CHECK(beamMi({{1.0, 0.0}, {1.1, 0.0}}, p) == Approx(0.0).margin(1e-9));
}

TEST_CASE("MI agrees with an independent brute-force integration", "[information][mi][oracle]") {
  std::mt19937 g(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 12; ++trial) {
    const int c = 1 + trial % 7;
    std::vector<oracle::Cell> cells;
    std::vector<BeamSample> beam;
    for (int i = 0; i < c; ++i) {
      cells.push_back({0.3 + 0.1 * i, 0.05 + 0.9 * u(g)});
      beam.push_back({cells.back().range_m, cells.back().occupancy});
    }
    BeamParams p;
    p.sigma_m = trial % 2 ? 0.03 : 0.08;
    p.z_min_m = 0.2;
    p.z_max_m = 0.35 + 0.1 * c;
    const double ref = oracle::miDefinition(cells, p.sigma_m, p.z_min_m, p.z_max_m);
    INFO("trial " << trial << " ref " << ref);
    CHECK(beamMi(beam, p, miExact()) == Approx(ref).epsilon(1e-8));
    CHECK(beamMi(beam, p) == Approx(ref).epsilon(1e-6));  // band 6 sigma
    MiOptions coarse;  // 1 node per sigma: still within 1e-3 (the benchmark's setting)
    coarse.nodes_per_sigma = 1.0;
    CHECK(beamMi(beam, p, coarse) == Approx(ref).epsilon(1e-3));
  }
}

TEST_CASE("banded MI matches exact MI on long beams", "[information][mi]") {
  std::mt19937 g(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<BeamSample> b;
    for (int i = 0; i < 100 + 30 * trial; ++i) b.push_back({0.55 + 0.1 * i, 0.3 * u(g)});
    BeamParams p;
    p.z_max_m = b.back().range_m + 0.05;
    const double e = beamMi(b, p, miExact());
    CHECK(beamMi(b, p) == Approx(e).epsilon(1e-6));
    CHECK(std::isfinite(e));
  }
}

TEST_CASE("FSMI: cell gain is the KL divergence of the log-odds update", "[information][fsmi]") {
  for (double o : {0.0, 0.1, 0.5, 0.9, 1.0}) {
    for (double delta : {0.4 / 0.6, 0.7 / 0.3, 5.0}) {
      // Posterior from the odds update r' = r delta (occupied over free), then KL(post || prior).
      double kl = 0.0;
      if (o > 0.0 && o < 1.0) {
        const double post = 1.0 / (1.0 + std::exp(-(std::log(o / (1 - o)) + std::log(delta))));
        kl = post * std::log(post / o) + (1 - post) * std::log((1 - post) / (1 - o));
      }
      CHECK(fsmiCellGain(delta, o) == Approx(kl).margin(1e-12));
      // The original form with r = o / (1 - o).
      if (o > 0.0 && o < 1.0) {
        const double r = o / (1 - o);
        CHECK(fsmiCellGain(delta, o) ==
              Approx(std::log((r + 1) / (r + 1 / delta)) - std::log(delta) / (r * delta + 1))
                  .margin(1e-12));
      }
    }
  }
}

TEST_CASE("FSMI closed-form limits: a perfect sensor gives the first-hit entropy",
          "[information][fsmi]") {
  // delta_occ -> inf, delta_emp -> 0: f -> -log o and -log(1 - o) (range_mi test/fsmi.cpp), so
  // uniform FSMI -> H(e); with well separated means and small sigma, Shannon MI -> H(e) too.
  std::mt19937 g(4);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<BeamSample> b;
    for (int i = 0; i < 2 + trial; ++i) b.push_back({1.0 + 1.0 * i, u(g)});
    BeamParams p;
    p.sigma_m = 0.01;
    p.z_max_m = b.back().range_m + 1.0;
    FsmiOptions f;
    f.delta_occ = 1e12;
    f.delta_emp = 1e-12;
    f.uniform = true;
    const double h = eventEntropy(b);
    CHECK(beamFsmi(b, p, f) == Approx(h).epsilon(1e-8));
    f.uniform = false;  // Gaussian G: readings stay in their cell (cells 1 m, sigma 0.01)
    CHECK(beamFsmi(b, p, f) == Approx(h).epsilon(1e-8));
    CHECK(beamMi(b, p) == Approx(h).epsilon(1e-6));
  }
}

TEST_CASE("FSMI equals its definition summed over all maps", "[information][fsmi][oracle]") {
  std::mt19937 g(6);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double d_occ = 0.7 / 0.3, d_emp = 0.4 / 0.6;
  auto kl = [](double o, double delta) {  // KL of the odds update, from probabilities
    if (o <= 0.0 || o >= 1.0) return 0.0;
    const double post = o * delta / (o * delta + 1 - o);
    return post * std::log(post / o) + (1 - post) * std::log((1 - post) / (1 - o));
  };
  for (int trial = 0; trial < 10; ++trial) {
    const int c = 2 + trial % 6;
    std::vector<BeamSample> b;
    for (int i = 0; i < c; ++i) b.push_back({0.7 + 0.1 * i, u(g)});
    BeamParams p;
    p.sigma_m = 0.05;
    p.z_max_m = 0.7 + 0.1 * c;
    std::vector<double> lo(c), hi(c);
    for (int i = 0; i < c; ++i) {
      lo[i] = b[i].range_m - 0.05;
      hi[i] = b[i].range_m + 0.05;
    }
    // Gain of a reading in cell k (k = -1: before the beam, k = c: max range / beyond).
    auto gain = [&](int k) {
      if (k < 0) return 0.0;
      double s = 0.0;
      for (int i = 0; i < std::min(k, c); ++i) s += kl(b[i].occupancy, d_emp);
      if (k < c) s += kl(b[k].occupancy, d_occ);
      return s;
    };
    auto Phi = [](double x) { return 0.5 * (1.0 + std::erf(x / std::sqrt(2.0))); };
    double ref = 0.0;
    for (uint64_t bits = 0; bits < (uint64_t{1} << c); ++bits) {
      double pm = 1.0;
      int first = -1;
      for (int i = 0; i < c; ++i) {
        const bool occ = (bits >> i) & 1u;
        pm *= occ ? b[i].occupancy : 1 - b[i].occupancy;
        if (occ && first < 0) first = i;
      }
      const double mu = first < 0 ? p.z_max_m : oracle::clampMean(b[first].range_m, 0.5, p.z_max_m);
      double e = Phi((lo[0] - mu) / p.sigma_m) * gain(-1);
      for (int k = 0; k < c; ++k)
        e += (Phi((hi[k] - mu) / p.sigma_m) - Phi((lo[k] - mu) / p.sigma_m)) * gain(k);
      e += (1.0 - Phi((hi[c - 1] - mu) / p.sigma_m)) * gain(c);
      ref += pm * e;
    }
    FsmiOptions f;
    f.band_sigmas = std::numeric_limits<double>::infinity();
    CHECK(beamFsmi(b, p, f) == Approx(ref).epsilon(1e-10));
    FsmiOptions banded;
    CHECK(beamFsmi(b, p, banded) == Approx(ref).epsilon(1e-7));
  }
}
