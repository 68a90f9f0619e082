// Quick start, "Map a PCD sequence" (docs/quickstart.md): every frame of a directory of PCDs
// into a voxel occupancy map.
//   map_sequence data/sequences/slambook2_living_room/pcd_stride2
#include <cstdio>

#include "check.hpp"
// [quickstart:map_sequence]
#include "csqmi/io/sequence.hpp"
#include "csqmi/mapping/scan_integrator.hpp"
using namespace csqmi;
// [/quickstart]

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: map_sequence DIR_OF_PCDS\n");
    return 2;
  }
  const std::string dir = argv[1];
  // [quickstart:map_sequence]
  // A directory of .pcd files in natural order; each file's VIEWPOINT is its pose. Every header
  // is validated here, so a bad file fails before any work.
  const std::unique_ptr<io::FrameSource> source = io::openSequence({dir});

  mapping::MapConfig map_config;
  map_config.resolution_m = 0.05;
  mapping::OccupancyMap map(map_config);
  mapping::IntegratorConfig integrator_config;
  integrator_config.max_range_m = 4.5;  // clear space up to 4.5 m (the paper's RGB-D range)
  mapping::ScanIntegrator integrator(map, integrator_config);

  mapping::ScanStats total;
  for (size_t i = 0; i < source->size(); ++i) {
    const io::Frame frame = source->frame(i);  // loaded lazily, one at a time
    total += integrator.integrate(frame.S_points, frame.T_W_S);
  }
  const mapping::CellCounts cells = map.countCells();  // cells.free, cells.occupied
  // [/quickstart]
  std::printf("%zu frames, %zu rays: %zu known cells (%zu free, %zu occupied)\n", source->size(),
              total.points_used, cells.known(), cells.free, cells.occupied);

  // What the data implies: five frames, rays cast, both free and occupied cells, and each
  // camera stands in free space (its own cell is crossed by every one of its rays).
  example::check(source->size() == 5, "the sequence has 5 frames");
  example::check(total.points_used > 0 && cells.free > 0 && cells.occupied > 0,
                 "rays were cast and the map has free and occupied cells");
  example::check(cells.known() == map.numKnown(), "free + occupied = known");
  bool cameras_free = true;
  for (size_t i = 0; i < source->size(); ++i) {
    const Eigen::Vector3d camera = source->frame(i).T_W_S.translation();
    cameras_free &= map.state(map.coordToKey(camera)) == mapping::CellState::kFree;
  }
  example::check(cameras_free, "every camera position is a free cell");
  return example::result();
}
