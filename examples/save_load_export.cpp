// Quick start, "Save and load" and "Export .bt" (docs/quickstart.md): csqmi's own map file (an
// exact round trip) and OctoMap's .bt (read by liboctomap, octovis, and csqmi::io::importBt).
//   save_load_export data/sequences/slambook2_living_room/pcd_stride2 OUT_DIR
#include <cstdio>
#include <filesystem>
#include <string>

#include "check.hpp"
#include "csqmi/io/sequence.hpp"
#include "csqmi/mapping/scan_integrator.hpp"
// [quickstart:save]
#include "csqmi/io/map_export.hpp"
#include "csqmi/mapping/map_file.hpp"
using namespace csqmi;
// [/quickstart]

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: save_load_export DIR_OF_PCDS OUT_DIR\n");
    return 2;
  }
  using namespace csqmi;
  const std::string out_dir = argv[2];
  mapping::OccupancyMap map;
  mapping::IntegratorConfig integrator_config;
  integrator_config.max_range_m = 4.5;
  mapping::ScanIntegrator integrator(map, integrator_config);
  const auto source = io::openSequence({argv[1]});
  for (size_t i = 0; i < source->size(); ++i) {
    const io::Frame frame = source->frame(i);
    integrator.integrate(frame.S_points, frame.T_W_S);
  }

  // [quickstart:save]
  // Save and load: resolution, occupancy parameters and every cell's log-odds, bit for bit.
  // Writers are atomic (temporary + rename); errors are csqmi::IoError / ParseError.
  const std::string map_path = out_dir + "/living_room.csqmi";
  mapping::saveMap(map, map_path);
  const mapping::OccupancyMap loaded = mapping::loadMap(map_path);

  // Export to OctoMap's binary tree (states only: occupied or free per cell), and read it back.
  const std::string bt_path = out_dir + "/living_room.bt";
  io::exportBt(map, bt_path);
  const mapping::OccupancyMap from_bt = io::importBt(bt_path);
  io::exportOccupiedPly(map, out_dir + "/occupied.ply");  // occupied centres + probability
  // [/quickstart]
  std::printf("saved %s and %s (%zu known cells)\n", map_path.c_str(), bt_path.c_str(),
              map.numKnown());

  bool same_values = loaded.numKnown() == map.numKnown() && loaded.resolution() == map.resolution();
  bool same_states = from_bt.numKnown() == map.numKnown();
  map.forEachKnown([&](const mapping::VoxelKey& key, float log_odds) {
    const float* back = loaded.findLogOdds(key);
    same_values &= back != nullptr && *back == log_odds;
    same_states &= from_bt.state(key) == map.state(key);
  });
  example::check(map.numKnown() > 0, "the map has known cells");
  example::check(std::filesystem::file_size(out_dir + "/occupied.ply") > 0,
                 "the occupied cells were exported as PLY");
  example::check(same_values, "loadMap(saveMap(map)) has every cell with the same log-odds");
  example::check(same_states, "importBt(exportBt(map)) has every cell in the same state");
  return example::result();
}
