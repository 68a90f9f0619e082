// Quick start, "Query occupancy at a point" and "Iterate occupied cells" (docs/quickstart.md):
// one frame into a map, then what the map says about points along one of its rays.
//   query_map data/sequences/slambook2_living_room/pcd_stride2
#include <cmath>
#include <cstdio>
#include <set>

#include "check.hpp"
#include "csqmi/io/sequence.hpp"
#include "csqmi/mapping/scan_integrator.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: query_map DIR_OF_PCDS\n");
    return 2;
  }
  using namespace csqmi;
  using mapping::CellState;
  const std::string dir = argv[1];
  const io::Frame frame = io::openSequence({dir})->frame(0);
  mapping::OccupancyMap map;  // 0.1 m cells, OctoMap's hit 0.7 / miss 0.4
  mapping::IntegratorConfig integrator_config;
  integrator_config.max_range_m = 4.5;
  mapping::ScanIntegrator integrator(map, integrator_config);
  integrator.integrate(frame.S_points, frame.T_W_S);

  // The world point of a pixel near the image centre, and the camera it was seen from.
  const Eigen::Vector3d camera = frame.T_W_S.translation();
  Eigen::Vector3d W_point = camera;
  for (size_t i = frame.S_points.size() / 2 + frame.width / 2; i < frame.S_points.size(); ++i) {
    const Eigen::Vector3d p = frame.T_W_S * frame.S_points[i].cast<double>();
    if (p.allFinite() && (p - camera).norm() < 4.5) {
      W_point = p;
      break;
    }
  }

  // Query: key of the cell containing a point, then its state and probability (0.5 if unknown).
  // [quickstart:query]
  const mapping::VoxelKey key = map.coordToKey(W_point);  // throws OutOfRange if not representable
  const mapping::CellState state = map.state(key);       // kUnknown, kFree or kOccupied
  const double p = map.probability(key);                 // occupancy probability, 0.5 if unknown
  const float* log_odds = map.findLogOdds(key);          // nullptr when the cell is unknown
  // [/quickstart]
  const mapping::VoxelKey hit_cell = key;
  std::printf("point (%.2f, %.2f, %.2f): %s, p = %.3f, log-odds %.3f\n", W_point.x(), W_point.y(),
              W_point.z(), state == CellState::kOccupied ? "occupied" : "not occupied", p,
              log_odds ? *log_odds : std::nanf(""));

  // Iterate: every occupied cell with its log-odds.
  // [quickstart:iterate]
  std::set<mapping::VoxelKey> occupied;
  size_t known = 0;
  map.forEachOccupied([&](const mapping::VoxelKey& cell, float /*log_odds*/) {
    const Eigen::Vector3d centre = map.keyToCenter(cell);  // world frame, metres
    occupied.insert(map.coordToKey(centre));
  });
  map.forEachKnown([&](const mapping::VoxelKey&, float) { ++known; });  // free and occupied
  // [/quickstart]
  example::check(known == map.numKnown(), "forEachKnown visits every known cell");
  std::printf("%zu occupied cells of %zu known\n", occupied.size(), map.numKnown());

  // What one scan implies, computed here from the points themselves: the occupied cells are
  // exactly the cells of the points within range (a hit wins over a miss within a scan), each
  // hit once (p = 0.7); a cell on the ray that holds no point was crossed once (p = 0.4).
  std::set<mapping::VoxelKey> endpoints;
  for (const Eigen::Vector3f& S_p : frame.S_points) {
    const Eigen::Vector3d p = frame.T_W_S * S_p.cast<double>();
    if (p.allFinite() && (p - camera).squaredNorm() <= 4.5 * 4.5)
      endpoints.insert(map.coordToKey(p));
  }
  example::check(W_point != camera, "found a point within range near the image centre");
  example::check(map.state(hit_cell) == CellState::kOccupied &&
                     std::abs(map.probability(hit_cell) - 0.7) < 1e-6,
                 "the point's cell is occupied with p = 0.7 (one hit)");
  example::check(occupied == endpoints, "occupied cells = the cells of the points within range");
  size_t checked = 0;
  bool along_ray_free = true;
  for (double t = 0.1; t < 0.9; t += 0.1) {
    const mapping::VoxelKey k = map.coordToKey(camera + t * (W_point - camera));
    if (endpoints.count(k) || k == hit_cell) continue;
    along_ray_free &= map.state(k) == CellState::kFree && std::abs(map.probability(k) - 0.4) < 1e-6;
    ++checked;
  }
  example::check(checked > 0 && along_ray_free, "cells along the ray are free with p = 0.4");
  return example::result();
}
