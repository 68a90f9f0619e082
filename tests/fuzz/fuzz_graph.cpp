// Fuzz target: the OctoMap .graph reader, both readScanGraph (every node at once) and the lazy
// FrameSource of openSequence (layout first, points per node); the two must agree.
#include <cstdint>
#include <cstdlib>

#include "csqmi/core/error.hpp"
#include "csqmi/io/sequence.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static csqmi::fuzz::ScratchFile file(".graph");
  const std::string& path = file.write(data, size);
  std::vector<csqmi::io::Frame> frames;
  bool all_ok = false;
  try {
    frames = csqmi::io::readScanGraph(path);
    all_ok = true;
  } catch (const csqmi::Error&) {
  }
  try {
    const auto source = csqmi::io::openSequence({path});
    if (!all_ok) std::abort();  // one accepts what the other rejects
    if (source->size() != frames.size()) std::abort();
    for (size_t i = 0; i < source->size(); ++i) {
      const csqmi::io::Frame f = source->frame(i);
      if (f.S_points.size() != frames[i].S_points.size()) std::abort();
      if (!f.T_W_S.matrix().allFinite()) std::abort();
      if (!f.T_W_S.isApprox(frames[i].T_W_S)) std::abort();
    }
  } catch (const csqmi::Error&) {
    // openSequence of an empty graph (no node) is an error; readScanGraph returns no frame.
    if (all_ok && !frames.empty()) std::abort();
  }
  return 0;
}
