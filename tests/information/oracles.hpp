#pragma once
// Independent test oracles for the information module: brute force over all maps of a beam (or
// of a few beams), with the z-integrals done either numerically or with the Gaussian product
// identity. None of this calls the code under test.
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

namespace csqmi::information::oracle {

struct Cell {
  double range_m;
  double occupancy;
};

inline double clampMean(double d, double z_min, double z_max) {
  return d <= z_min ? 0.0 : (d >= z_max ? z_max : d);
}

inline double gauss(double x, double var) {
  return std::exp(-0.5 * x * x / var) / std::sqrt(2.0 * M_PI * var);
}

/// A map instantiation of a single beam: probability and returned mean.
struct MapOutcome {
  double prob;
  double mean;
};

/// Every one of the 2^C maps of a beam.
inline std::vector<MapOutcome> enumerateBeamMaps(const std::vector<Cell>& cells, double z_min,
                                                 double z_max) {
  const size_t c = cells.size();
  std::vector<MapOutcome> out;
  for (uint64_t bits = 0; bits < (uint64_t{1} << c); ++bits) {
    double p = 1.0;
    double mean = z_max;
    bool hit = false;
    for (size_t i = 0; i < c; ++i) {
      const bool occ = (bits >> i) & 1u;
      p *= occ ? cells[i].occupancy : 1.0 - cells[i].occupancy;
      if (occ && !hit) {
        hit = true;
        mean = clampMean(cells[i].range_m, z_min, z_max);
      }
    }
    out.push_back({p, mean});
  }
  return out;
}

/// Composite Simpson nodes/weights on [a, b] with n (even) intervals.
inline void simpson(double a, double b, int n, std::vector<double>* z, std::vector<double>* w) {
  z->resize(n + 1);
  w->resize(n + 1);
  const double h = (b - a) / n;
  for (int i = 0; i <= n; ++i) {
    (*z)[i] = a + i * h;
    (*w)[i] = h / 3.0 * (i == 0 || i == n ? 1.0 : (i % 2 ? 4.0 : 2.0));
  }
}

/// Charrow et al. 2015, eq. (4) by brute force: sums over all 2^C maps, integrals over z by
/// Simpson's rule on a fine grid.
inline double csqmiDefinition(const std::vector<Cell>& cells, double sigma, double z_min,
                              double z_max) {
  const auto maps = enumerateBeamMaps(cells, z_min, z_max);
  double lo = 0.0, hi = z_max;
  for (const auto& m : maps) {
    lo = std::min(lo, m.mean);
    hi = std::max(hi, m.mean);
  }
  std::vector<double> z, w;
  const int n = 2 * static_cast<int>(std::ceil((hi - lo + 20 * sigma) / (sigma / 40.0) / 2.0));
  simpson(lo - 10 * sigma, hi + 10 * sigma, n, &z, &w);
  const double var = sigma * sigma;
  std::vector<double> pz(z.size(), 0.0);
  for (const auto& m : maps)
    for (size_t i = 0; i < z.size(); ++i) pz[i] += m.prob * gauss(z[i] - m.mean, var);
  double sum_p2 = 0.0, t1 = 0.0, t3 = 0.0, int_pz2 = 0.0;
  for (size_t i = 0; i < z.size(); ++i) int_pz2 += w[i] * pz[i] * pz[i];
  for (const auto& m : maps) {
    const double p2 = m.prob * m.prob;
    sum_p2 += p2;
    double a = 0.0, b = 0.0;
    for (size_t i = 0; i < z.size(); ++i) {
      const double g = gauss(z[i] - m.mean, var);
      a += w[i] * g * g;      // integral p(z|c)^2
      b += w[i] * g * pz[i];  // integral p(z|c) p(z)
    }
    t1 += p2 * a;  // sum int p^2(m, z) dz
    t3 += p2 * b;  // sum int p(m, z) p(m) p(z) dz
  }
  const double t2 = sum_p2 * int_pz2;  // sum int p^2(m) p^2(z) dz
  return -std::log(t3 * t3 / (t1 * t2));
}

/// Shannon MI I[m; z] = sum_c p(c) int p(z|c) log(p(z|c) / p(z)) dz by brute force and Simpson.
inline double miDefinition(const std::vector<Cell>& cells, double sigma, double z_min,
                           double z_max) {
  const auto maps = enumerateBeamMaps(cells, z_min, z_max);
  std::vector<double> z, w;
  const int n = 2 * static_cast<int>(std::ceil((z_max + 24 * sigma) / (sigma / 50.0) / 2.0));
  simpson(-12 * sigma, z_max + 12 * sigma, n, &z, &w);
  const double var = sigma * sigma;
  std::vector<double> pz(z.size(), 0.0);
  for (const auto& m : maps)
    for (size_t i = 0; i < z.size(); ++i) pz[i] += m.prob * gauss(z[i] - m.mean, var);
  double mi = 0.0;
  for (const auto& m : maps) {
    if (m.prob == 0.0) continue;
    double acc = 0.0;
    for (size_t i = 0; i < z.size(); ++i) {
      const double g = gauss(z[i] - m.mean, var);
      if (g > 0.0 && pz[i] > 0.0) acc += w[i] * g * std::log(g / pz[i]);
    }
    mi += m.prob * acc;
  }
  return mi;
}

/// A beam over shared cells: cell ids index a common occupancy table.
struct SharedBeam {
  std::vector<int> cell_ids;
  std::vector<double> ranges;
};

/// Exact joint CSQMI of several beams over a small map (eq. 4): enumerate every instantiation of
/// the uncertain cells (o not 0 or 1), group maps by the vector of returned means, and use
/// integral p(z|c) p(z|c') dz = prod_b N(mu_b(c) - mu_b(c'); 2 sigma^2) (beams are independent
/// given the map). Normalisation constants cancel and are left out.
inline double jointCsqmi(const std::vector<double>& occupancy, const std::vector<SharedBeam>& beams,
                         double sigma, double z_min, double z_max) {
  std::vector<int> uncertain;
  for (size_t i = 0; i < occupancy.size(); ++i)
    if (occupancy[i] > 1e-7 && occupancy[i] < 1.0 - 1e-7) uncertain.push_back(static_cast<int>(i));
  std::map<std::vector<double>, std::pair<double, double>> groups;  // means -> (P, Q)
  std::vector<int> state(occupancy.size());
  for (uint64_t bits = 0; bits < (uint64_t{1} << uncertain.size()); ++bits) {
    double p = 1.0;
    for (size_t i = 0; i < occupancy.size(); ++i) state[i] = occupancy[i] >= 0.5 ? 1 : 0;
    for (size_t u = 0; u < uncertain.size(); ++u) {
      const int id = uncertain[u];
      state[id] = (bits >> u) & 1u;
      p *= state[id] ? occupancy[id] : 1.0 - occupancy[id];
    }
    std::vector<double> means;
    for (const auto& b : beams) {
      double mu = z_max;
      for (size_t k = 0; k < b.cell_ids.size(); ++k) {
        if (state[b.cell_ids[k]]) {
          mu = clampMean(b.ranges[k], z_min, z_max);
          break;
        }
      }
      means.push_back(mu);
    }
    auto& g = groups[means];
    g.first += p;
    g.second += p * p;
  }
  std::vector<std::vector<double>> mu;
  std::vector<double> P, Q;
  for (const auto& [m, pq] : groups) {
    mu.push_back(m);
    P.push_back(pq.first);
    Q.push_back(pq.second);
  }
  const double a = 1.0 / (4.0 * sigma * sigma);
  double sum_q = 0.0, s2 = 0.0, s3 = 0.0;
  for (size_t g = 0; g < mu.size(); ++g) {
    sum_q += Q[g];
    for (size_t h = 0; h < mu.size(); ++h) {
      double d2 = 0.0;
      for (size_t b = 0; b < beams.size(); ++b) d2 += (mu[g][b] - mu[h][b]) * (mu[g][b] - mu[h][b]);
      const double k = std::exp(-a * d2);
      s2 += P[g] * P[h] * k;
      s3 += Q[g] * P[h] * k;
    }
  }
  // T1 = sum_q, T2 = sum_q s2, T3 = s3 (all times prod_b N(0; 2 sigma^2)).
  return std::log(sum_q) + std::log(sum_q * s2) - 2.0 * std::log(s3);
}

}  // namespace csqmi::information::oracle
