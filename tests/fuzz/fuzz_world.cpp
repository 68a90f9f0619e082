// Fuzz target: the world loaders of csqmi::sim (World::load: OctoMap .bt / .ot, voxel .pcd, meshes
// .stl / .ply / .obj), through the public API only. The first byte of the input picks the
// extension, the rest is the file. The cell limit is lowered so that a legitimately large world
// does not spend the fuzzer's memory and time; the limit check is part of what is tested.
#include <cstdint>
#include <cstdlib>

#include "csqmi/core/error.hpp"
#include "csqmi/sim/world.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static csqmi::fuzz::ScratchFile files[] = {
      csqmi::fuzz::ScratchFile(".w.bt"),  csqmi::fuzz::ScratchFile(".w.ot"),
      csqmi::fuzz::ScratchFile(".w.pcd"), csqmi::fuzz::ScratchFile(".w.stl"),
      csqmi::fuzz::ScratchFile(".w.ply"), csqmi::fuzz::ScratchFile(".w.obj")};
  if (size < 1) return 0;
  const size_t which = data[0] % 6;
  const std::string& path = files[which].write(data + 1, size - 1);
  csqmi::sim::SurfaceWorldOptions surface;
  // 2^18, not 2^22: the mesh voxeliser tests every cell of each triangle's bounding box, so a
  // few long triangles at 2^22 cells took > 10 s under ASan (0.24 s in Release) and stalled the
  // fuzzer on that one known slow path (input in corpus/world/regressions/, reported to sim).
  surface.max_cells = uint64_t{1} << 18;
  try {
    const csqmi::sim::World world = csqmi::sim::World::load(path, 0.1, surface);
    (void)world.bounds();
  } catch (const csqmi::Error&) {
  }
  return 0;
}
