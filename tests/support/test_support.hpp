#pragma once
// Shared helpers for the test suites: fixed-seed random generators and temp directories.
#include <cstdlib>
#include <random>
#include <string>

namespace csqmi::test {

/// Deterministic generator: every test that draws random cases uses a fixed seed.
inline std::mt19937_64& rng(uint64_t seed = 20150526) {
  static thread_local std::mt19937_64 gen(seed);
  return gen;
}

inline double uniform(std::mt19937_64& g, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(g);
}

/// A fresh directory under /tmp (not removed: small, and useful when a test fails).
inline std::string makeTempDir(const char* tag = "csqmi_test") {
  std::string tmpl = std::string("/tmp/") + tag + "_XXXXXX";
  char* d = mkdtemp(tmpl.data());
  if (d == nullptr) std::abort();
  return tmpl;
}

}  // namespace csqmi::test
