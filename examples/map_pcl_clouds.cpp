// Quick start, "Map pcl::PointCloud clouds" (docs/quickstart.md): the header-only PCL adapter
// inserts any pcl::PointCloud<PointT> with x, y, z, posed by its own VIEWPOINT.
//   map_pcl_clouds data/sequences/slambook2_living_room/pcd_stride2
#include <algorithm>
#include <cstdio>

#include "check.hpp"
// [quickstart:pcl]
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include "csqmi/io/sequence.hpp"  // io::listPcdFiles
#include "csqmi/mapping/pcl_adapter.hpp"
using namespace csqmi;
// [/quickstart]

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: map_pcl_clouds DIR_OF_PCDS\n");
    return 2;
  }
  const std::string dir = argv[1];
  mapping::MapConfig map_config;
  map_config.resolution_m = 0.05;
  mapping::IntegratorConfig integrator_config;
  integrator_config.max_range_m = 4.5;

  // [quickstart:pcl]
  mapping::OccupancyMap map(map_config);
  mapping::ScanIntegrator integrator(map, integrator_config);
  const std::vector<std::string> files = io::listPcdFiles(dir);  // natural order
  for (const std::string& file : files) {
    pcl::PointCloud<pcl::PointXYZ> cloud;  // any point type with x, y, z (PointXYZRGB, ...)
    if (pcl::io::loadPCDFile(file, cloud) != 0) {
      std::fprintf(stderr, "cannot read %s\n", file.c_str());
      return 1;
    }
    // Posed by the cloud's sensor_origin_ / sensor_orientation_ (its VIEWPOINT); or pass a Pose.
    mapping::insertPointCloud(integrator, cloud);
  }
  // [/quickstart]
  const mapping::CellCounts cells = map.countCells();
  std::printf("%zu clouds: %zu known cells (%zu free, %zu occupied)\n", files.size(), cells.known(),
              cells.free, cells.occupied);

  // The oracle: the same files through csqmi's own PCD reader (csqmi::io) give the same map.
  // PCL keeps the VIEWPOINT in float and csqmi in double, so a point on a cell boundary may land
  // in the neighbouring cell: require agreement on all but a tiny fraction of the cells.
  mapping::OccupancyMap reference(map_config);
  mapping::ScanIntegrator reference_integrator(reference, integrator_config);
  const auto source = io::openSequence({argv[1]});
  for (size_t i = 0; i < source->size(); ++i) {
    const io::Frame frame = source->frame(i);
    reference_integrator.integrate(frame.S_points, frame.T_W_S);
  }
  size_t differ = 0;
  reference.forEachKnown([&](const mapping::VoxelKey& key, float) {
    differ += map.state(key) != reference.state(key) ? 1 : 0;
  });
  std::printf("csqmi::io reader: %zu known cells; %zu cells in a different state\n",
              reference.numKnown(), differ);
  example::check(files.size() == 5 && cells.occupied > 0 && cells.free > 0,
                 "5 clouds mapped into free and occupied cells");
  example::check(differ * 1000 <= reference.numKnown(),
                 "the PCL path and csqmi's reader agree on >= 99.9% of the cells");
  const size_t larger = std::max(map.numKnown(), reference.numKnown());
  const size_t smaller = std::min(map.numKnown(), reference.numKnown());
  example::check((larger - smaller) * 1000 <= larger, "and on the number of known cells");
  return example::result();
}
