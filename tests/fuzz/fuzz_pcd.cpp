// Fuzz target: the PCD reader (readPcdHeader, readPcd, readPcdInto with reused buffers) on DATA
// ascii, binary and binary_compressed. Expected failures are csqmi::Error; anything else
// (crash, sanitizer report, std::bad_alloc, a different answer from the buffer-reusing path) is a
// bug.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "csqmi/core/error.hpp"
#include "csqmi/io/pcd.hpp"
#include "fuzz_support.hpp"

namespace {
bool samePoints(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    for (int d = 0; d < 3; ++d) {
      const float x = a[i][d], y = b[i][d];
      if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
    }
  }
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static csqmi::fuzz::ScratchFile file(".pcd");
  // Kept across inputs, as a sequence reader keeps them: stale contents must never leak into a
  // later result.
  static csqmi::io::PcdReadBuffers buffers;
  static csqmi::io::PcdCloud reused;
  const std::string& path = file.write(data, size);
  bool header_ok = false;
  csqmi::io::PcdHeader header;
  try {
    header = csqmi::io::readPcdHeader(path);
    header_ok = true;
  } catch (const csqmi::Error&) {
  }
  csqmi::io::PcdCloud cloud;
  bool read_ok = false;
  try {
    cloud = csqmi::io::readPcd(path);
    read_ok = true;
  } catch (const csqmi::Error&) {
  }
  bool into_ok = false;
  try {
    csqmi::io::readPcdInto(path, &reused, &buffers);
    into_ok = true;
  } catch (const csqmi::Error&) {
  }
  // The three entry points must agree on what is a valid file and on its contents.
  if (read_ok != into_ok || (read_ok && !header_ok)) std::abort();
  if (read_ok) {
    if (cloud.points.size() != cloud.header.points) std::abort();
    if (cloud.header.points != header.points) std::abort();
    if (!samePoints(cloud.points, reused.points)) std::abort();
    if (!cloud.T_W_S.matrix().allFinite()) std::abort();
  }
  return 0;
}
