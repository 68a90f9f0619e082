// Links only csqmi::mapping. Integrates one hand-made scan and checks hand-worked results.
#include <cstdio>
#include <vector>

#include "csqmi/mapping/map_stats.hpp"
#include "csqmi/mapping/scan_integrator.hpp"

int main() {
  using namespace csqmi::mapping;
  OccupancyMap map(MapConfig{0.1, {}});
  ScanIntegrator integrator(map, IntegratorConfig{});
  // One ray from the centre of cell (0,0,0) to x = 1.05: cells 0..9 free, cell 10 occupied.
  std::vector<Eigen::Vector3f> pts = {{1.0f, 0.0f, 0.0f}};
  const auto T = csqmi::makePose({0.05, 0.05, 0.05}, Eigen::Quaterniond::Identity());
  integrator.integrate(pts, T);
  const CellCounts c = map.countCells();
  const bool ok = c.free == 10 && c.occupied == 1 &&
                  map.state(VoxelKey(10, 0, 0)) == CellState::kOccupied &&
                  map.state(VoxelKey(4, 0, 0)) == CellState::kFree;
  std::printf("consumer: %zu free, %zu occupied -> %s\n", c.free, c.occupied, ok ? "OK" : "WRONG");
  return ok ? 0 : 1;
}
