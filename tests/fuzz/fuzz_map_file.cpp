// Fuzz target: csqmi's own map loader (loadMap). Each input is tried twice: as given (mostly
// stopped by the CRC) and with its trailing CRC-32 recomputed, so that the fuzzer reaches the
// block parser. A map that loads must survive a save / load round trip unchanged.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/map_file.hpp"
#include "fuzz_support.hpp"

namespace {
void tryLoad(const std::string& path, const std::string& copy_path) {
  using csqmi::mapping::OccupancyMap;
  using csqmi::mapping::VoxelKey;
  try {
    const OccupancyMap map = csqmi::mapping::loadMap(path);
    csqmi::mapping::saveMap(map, copy_path);
    const OccupancyMap again = csqmi::mapping::loadMap(copy_path);
    if (again.numKnown() != map.numKnown() || again.resolution() != map.resolution()) std::abort();
    map.forEachKnown([&](const VoxelKey& k, float v) {
      const auto w = again.logOdds(k);
      if (!w || *w != v || !std::isfinite(v)) std::abort();
    });
  } catch (const csqmi::Error&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static csqmi::fuzz::ScratchFile file(".csqmi");
  static csqmi::fuzz::ScratchFile copy(".copy.csqmi");
  tryLoad(file.write(data, size), copy.path());
  if (size >= 4) {
    std::vector<uint8_t> fixed(data, data + size);
    const uint32_t crc = csqmi::mapping::crc32(fixed.data(), size - 4);
    for (int i = 0; i < 4; ++i) fixed[size - 4 + i] = static_cast<uint8_t>(crc >> (8 * i));
    tryLoad(file.write(fixed.data(), size), copy.path());
  }
  return 0;
}
