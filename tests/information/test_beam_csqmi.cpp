// Single-beam CSQMI (Charrow et al. 2015, eq. (8)-(10)) against the definition, eq. (4).
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "csqmi/information/beam_csqmi.hpp"
#include "oracles.hpp"

using namespace csqmi::information;

namespace {

std::vector<BeamSample> toSamples(const std::vector<oracle::Cell>& c) {
  std::vector<BeamSample> s;
  for (const auto& x : c) s.push_back({x.range_m, x.occupancy});
  return s;
}

std::vector<BeamSample> randomBeam(std::mt19937& g, int cells, double start, double spacing,
                                   double o_lo = 0.0, double o_hi = 1.0) {
  std::uniform_real_distribution<double> u(o_lo, o_hi);
  std::vector<BeamSample> b;
  for (int i = 0; i < cells; ++i) b.push_back({start + spacing * i, u(g)});
  return b;
}

CsqmiOptions exact() {
  CsqmiOptions o;
  o.method = CsqmiMethod::kExact;
  return o;
}

}  // namespace

TEST_CASE("eq. (8) equals the definition (4) by brute force over all maps",
          "[information][csqmi][oracle]") {
  std::mt19937 g(20150526);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    const int c = 1 + trial % 10;
    std::vector<oracle::Cell> cells;
    const double start = 0.2 + 0.8 * u(g);
    for (int i = 0; i < c; ++i) cells.push_back({start + 0.1 * i, 0.02 + 0.96 * u(g)});
    const double sigma = trial % 2 ? 0.03 : 0.07;
    // z_max sometimes inside the beam, so that eq. (6) clamps some cells to z_max.
    const double z_max = std::max(0.6, start + 0.1 * (c - 1) + 0.6 * u(g) - 0.2);
    const double z_min = 0.5;
    BeamParams p;
    p.sigma_m = sigma;
    p.z_min_m = z_min;
    p.z_max_m = z_max;
    const double ref = oracle::csqmiDefinition(cells, sigma, z_min, z_max);
    const double got = beamCsqmi(toSamples(cells), p, exact());
    INFO("trial " << trial << " C=" << c << " ref=" << ref << " got=" << got);
    REQUIRE(ref > 1e-6);
    CHECK(std::abs(got - ref) / ref <= 1e-8);
    worst = std::max(worst, std::abs(got - ref) / ref);
  }
  WARN("eq. (8) vs eq. (4): worst relative error " << worst);
}

TEST_CASE("banded eq. (10) is within 1e-3 of exact on beams up to 500 cells",
          "[information][csqmi]") {
  std::mt19937 g(7);
  std::uniform_int_distribution<int> len(1, 500);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  BeamParams p;  // sigma 0.03, 0.1 m cells
  double worst = 0.0;
  for (int trial = 0; trial < 150; ++trial) {
    const int c = len(g);
    const auto beam = randomBeam(g, c, 0.05 + 0.1 * u(g), 0.1);
    p.z_max_m = beam.back().range_m + 0.05;
    p.z_min_m = std::min(0.5, p.z_max_m / 2);
    const double e = beamCsqmi(beam, p, exact());
    const double b = beamCsqmi(beam, p, CsqmiOptions{});
    if (e < 1e-9) continue;
    worst = std::max(worst, std::abs(b - e) / e);
  }
  CHECK(worst < 1e-3);
  WARN("banded vs exact, 150 random beams <= 500 cells: worst relative error " << worst);
  // A band that is too narrow (beta = 0.5 keeps no neighbour at 0.1 m spacing) must show error:
  // the test above can fail.
  CsqmiOptions narrow;
  narrow.beta = 0.5;
  const auto beam = randomBeam(g, 50, 1.0, 0.1, 0.3, 0.7);
  p.z_max_m = 6.1;
  const double e = beamCsqmi(beam, p, exact());
  CHECK(std::abs(beamCsqmi(beam, p, narrow) - e) / e > 1e-3);
}

TEST_CASE("CSQMI properties: >= 0, 0 when known, blind behind a certain hit and beyond z_max",
          "[information][csqmi]") {
  std::mt19937 g(3);
  BeamParams p;
  for (int trial = 0; trial < 200; ++trial) {
    const auto beam = randomBeam(g, 1 + trial % 60, 0.05, 0.1);
    CHECK(beamCsqmi(beam, p, exact()) >= 0.0);
    CHECK(beamCsqmi(beam, p) >= 0.0);
  }
  // Known beams: any mix of 0 and 1.
  for (int trial = 0; trial < 50; ++trial) {
    auto beam = randomBeam(g, 1 + trial, 0.05, 0.1);
    for (auto& c : beam) c.occupancy = c.occupancy < 0.8 ? 0.0 : 1.0;
    CHECK(beamCsqmi(beam, p, exact()) == Approx(0.0).margin(1e-12));
  }
  // Cells behind a certain hit change nothing.
  auto front = randomBeam(g, 12, 0.55, 0.1, 0.1, 0.9);
  front.push_back({front.back().range_m + 0.1, 1.0});
  const double base = beamCsqmi(front, p, exact());
  auto longer = front;
  for (int i = 0; i < 20; ++i) longer.push_back({longer.back().range_m + 0.1, 0.5});
  CHECK(beamCsqmi(longer, p, exact()) == base);
  // Cells beyond z_max merge with the no-hit event (exact): same value.
  auto upto = randomBeam(g, 30, 1.05, 0.1, 0.1, 0.9);  // last range 3.95
  auto past = upto;
  for (int i = 0; i < 15; ++i) past.push_back({4.6 + 0.1 * i, 0.5});
  CHECK(beamCsqmi(past, p, exact()) == Approx(beamCsqmi(upto, p, exact())).epsilon(1e-12));
  // Cells before z_min all map to mean 0 and are merged (exact): compare with the brute-force
  // definition, and with the hand value -log(0.875^2 + 0.125^2) (K(0, z_max) ~ 0).
  const std::vector<BeamSample> near{{0.1, 0.5}, {0.2, 0.5}, {0.3, 0.5}};
  const double merged = beamCsqmi(near, p, exact());
  CHECK(merged == Approx(oracle::csqmiDefinition({{0.1, 0.5}, {0.2, 0.5}, {0.3, 0.5}}, p.sigma_m,
                                                 p.z_min_m, p.z_max_m))
                      .epsilon(1e-9));
  CHECK(merged == Approx(-std::log(0.875 * 0.875 + 0.125 * 0.125)).epsilon(1e-9));
}

TEST_CASE("single unknown cell far from z_max tends to ln 2", "[information][csqmi]") {
  BeamParams p;
  p.z_max_m = 4.5;
  CHECK(beamCsqmi({{2.0, 0.5}}, p, exact()) == Approx(std::log(2.0)).epsilon(1e-12));
}

TEST_CASE("5000-cell beams stay finite in double and float", "[information][csqmi][robust]") {
  std::mt19937 g(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 5000;
  BeamParams p;
  p.z_max_m = 0.05 + 0.1 * n;
  for (int kind = 0; kind < 4; ++kind) {
    std::vector<BeamSample> d;
    std::vector<BeamSampleF> f;
    for (int i = 0; i < n; ++i) {
      double o = 0.5;
      if (kind == 1) o = u(g);
      if (kind == 2) o = u(g) < 0.5 ? 0.0 : (u(g) < 0.5 ? 1.0 : 0.5);
      if (kind == 3) o = 0.01 * u(g);  // long, nearly free beam: no early end
      d.push_back({0.05 + 0.1 * i, o});
      f.push_back({static_cast<float>(0.05 + 0.1 * i), static_cast<float>(o)});
    }
    for (CsqmiMethod m : {CsqmiMethod::kExact, CsqmiMethod::kBanded}) {
      CsqmiOptions o;
      o.method = m;
      const double vd = beamCsqmi<double>(d.data(), d.size(), p, o).nats;
      const float vf = beamCsqmi<float>(f.data(), f.size(), p, o).nats;
      INFO("kind " << kind << " method " << static_cast<int>(m) << " double " << vd << " float "
                   << vf);
      CHECK(std::isfinite(vd));
      CHECK(std::isfinite(vf));
      CHECK(vd >= 0.0);
      CHECK(vf >= 0.0f);
      CHECK(vf == Approx(vd).epsilon(1e-3).margin(1e-5));
    }
  }
}

TEST_CASE("an all-unknown beam saturates with length", "[information][csqmi][robust]") {
  BeamParams p;
  double first = -1.0;
  for (int n : {10, 50, 500, 5000}) {
    std::vector<BeamSample> b;
    for (int i = 0; i < n; ++i) b.push_back({1.0 + 0.1 * i, 0.5});
    p.z_max_m = 1.0 + 0.1 * n;
    const double v = beamCsqmi(b, p);
    if (first < 0) first = v;
    CHECK(v == Approx(first).epsilon(1e-5));
  }
  // sigma -> 0 limit of the saturated value: -log(sum p^2) = ln 3 (p_k = 2^-k = v_k).
  BeamParams sharp = p;
  sharp.sigma_m = 1e-4;
  std::vector<BeamSample> b;
  for (int i = 0; i < 200; ++i) b.push_back({1.0 + 0.1 * i, 0.5});
  sharp.z_max_m = 30.0;
  CHECK(beamCsqmi(b, sharp) == Approx(std::log(3.0)).epsilon(1e-9));
  WARN("all-unknown beam, sigma 0.03 m, 0.1 m cells from 1 m: " << first << " nats");
}

TEST_CASE("early stop stays within its a posteriori bound", "[information][csqmi]") {
  std::mt19937 g(5);
  BeamParams p;
  int stopped = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const auto beam = randomBeam(g, 20 + trial, 0.05, 0.1, 0.0, 0.6);
    p.z_max_m = beam.back().range_m + 0.05;
    for (double eps : {1e-2, 1e-4, 1e-8}) {
      CsqmiOptions o = exact();
      o.early_stop_epsilon = eps;
      const auto r = beamCsqmi<double>(beam.data(), beam.size(), p, o);
      const double e = beamCsqmi(beam, p, exact());
      if (r.stopped_early) {
        ++stopped;
        CHECK(r.cells_used < beam.size());
        CHECK(std::abs(r.nats - e) <= r.error_bound_nats);
      } else {
        CHECK(r.nats == e);
      }
    }
  }
  CHECK(stopped > 100);
}

TEST_CASE("T repeated measurements: closed form equals the brute-force joint (Fig. 5)",
          "[information][csqmi][fig5]") {
  std::mt19937 g(9);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  for (int trial = 0; trial < 6; ++trial) {
    const int c = 2 + trial % 3;
    std::vector<double> occ;
    oracle::SharedBeam beam;
    std::vector<BeamSample> samples;
    for (int i = 0; i < c; ++i) {
      occ.push_back(u(g));
      beam.cell_ids.push_back(i);
      beam.ranges.push_back(1.0 + 0.1 * i);
      samples.push_back({1.0 + 0.1 * i, occ.back()});
    }
    BeamParams p;
    p.sigma_m = 0.06;
    for (int t = 1; t <= 3; ++t) {
      const std::vector<oracle::SharedBeam> beams(t, beam);
      const double ref = oracle::jointCsqmi(occ, beams, p.sigma_m, p.z_min_m, p.z_max_m);
      CsqmiOptions o = exact();
      o.repeat = t;
      CHECK(beamCsqmi(samples, p, o) == Approx(ref).epsilon(1e-10));
    }
  }
}

TEST_CASE("Fig. 5: the true CSQMI of repeated looks saturates, growth depends on sigma",
          "[information][csqmi][fig5]") {
  // 10 cells at o = 0.5, 0.1 m apart (expected: +5.8%, +63%, +168% for sigma 0.03, 0.06, 0.1).
  std::vector<BeamSample> b;
  for (int i = 0; i < 10; ++i) b.push_back({1.0 + 0.1 * i, 0.5});
  const double expect[3] = {5.8, 63.3, 168.1};
  const double sigmas[3] = {0.03, 0.06, 0.1};
  for (int s = 0; s < 3; ++s) {
    BeamParams p;
    p.sigma_m = sigmas[s];
    p.z_max_m = 4.5;
    CsqmiOptions o = exact();
    const double one = beamCsqmi(b, p, o);
    double prev = one;
    for (int t : {2, 5, 20, 100}) {
      o.repeat = t;
      const double v = beamCsqmi(b, p, o);
      CHECK(v >= prev - 1e-12);  // grows with T ...
      CHECK(v < t * one);        // ... slower than the independence sum T * I_1
      prev = v;
    }
    o.repeat = 1000000;
    const double limit = beamCsqmi(b, p, o);
    CHECK(100.0 * (limit / one - 1.0) == Approx(expect[s]).margin(0.1));
  }
}
