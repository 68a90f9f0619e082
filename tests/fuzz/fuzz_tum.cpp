// Fuzz target: the TUM trajectory reader (readTumTrajectory) and openSequence with a trajectory.
// Every pose it returns must be finite with a unit rotation; expected failures are csqmi::Error.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "csqmi/core/error.hpp"
#include "csqmi/io/sequence.hpp"
#include "fuzz_support.hpp"

#ifndef CSQMI_FUZZ_PCD
#error "CSQMI_FUZZ_PCD must name a small bundled PCD file"
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static csqmi::fuzz::ScratchFile file(".txt");
  const std::string& path = file.write(data, size);
  std::vector<csqmi::io::TumPose> poses;
  try {
    poses = csqmi::io::readTumTrajectory(path);
  } catch (const csqmi::Error&) {
    return 0;
  }
  for (const auto& p : poses) {
    if (!std::isfinite(p.stamp_s) || !p.T_W_S.matrix().allFinite()) std::abort();
    const Eigen::Matrix3d R = p.T_W_S.linear();
    if (!(R.transpose() * R).isIdentity(1e-6)) std::abort();
  }
  // One PCD file: a one-pose trajectory must be accepted, any other count rejected.
  try {
    const auto source = csqmi::io::openSequence({CSQMI_FUZZ_PCD}, path);
    if (poses.size() != 1 || source->size() != 1) std::abort();
    const csqmi::io::Frame f = source->frame(0);
    if (!f.T_W_S.isApprox(poses[0].T_W_S) || f.stamp_s != poses[0].stamp_s) std::abort();
  } catch (const csqmi::Error&) {
    if (poses.size() == 1) std::abort();
  }
  return 0;
}
