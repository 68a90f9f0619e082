// Fuzz target: the OctoMap .bt / .ot importer (importBt). The file type comes from the header
// line, not the extension. The cell limit is lowered from the default 2^28 so that one input
// cannot spend the fuzzer's memory and time budget on a legitimately huge tree; the limit check
// itself is what is under test.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "csqmi/core/error.hpp"
#include "csqmi/io/map_export.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static csqmi::fuzz::ScratchFile file(".bt");
  const std::string& path = file.write(data, size);
  constexpr uint64_t kMaxCells = uint64_t{1} << 20;
  try {
    const csqmi::mapping::OccupancyMap map = csqmi::io::importBt(path, {}, kMaxCells);
    if (map.numKnown() > kMaxCells) std::abort();
    if (!(map.resolution() > 0.0) || !std::isfinite(map.resolution())) std::abort();
    size_t n = 0;
    map.forEachKnown([&](const csqmi::mapping::VoxelKey&, float v) {
      if (!std::isfinite(v)) std::abort();
      ++n;
    });
    if (n != map.numKnown()) std::abort();
  } catch (const csqmi::Error&) {
  }
  return 0;
}
