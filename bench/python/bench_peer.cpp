// The C++ peer of bench_python.py: probability of N points by the loop a C++ user of
// csqmi::mapping writes (coordToKeyChecked + probability per point), timed in C++ around the loop
// only, on the map the Python module holds (passed as a file path and loaded here).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <chrono>

#include "csqmi/mapping/map_file.hpp"
#include "csqmi/mapping/occupancy_map.hpp"

namespace py = pybind11;

PYBIND11_MODULE(csqmi_bench_peer, m) {
  // module_local: csqmi._csqmi registers the same C++ type as csqmi.OccupancyMap.
  py::class_<csqmi::mapping::OccupancyMap>(m, "PeerMap", py::module_local());
  m.def("load", [](const std::string& path) { return csqmi::mapping::loadMap(path); });
  // Seconds for one pass of the loop over points (N, 3) float64 C-contiguous; out (N,) float64.
  m.def("probability_loop",
        [](const csqmi::mapping::OccupancyMap& map, py::array_t<double, py::array::c_style> points,
           py::array_t<double> out) {
          const double* p = points.data();
          double* o = out.mutable_data();
          const ssize_t n = points.shape(0);
          py::gil_scoped_release release;
          const auto t0 = std::chrono::steady_clock::now();
          for (ssize_t i = 0; i < n; ++i) {
            csqmi::mapping::VoxelKey k;
            o[i] = map.coordToKeyChecked(Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]), &k)
                       ? map.probability(k)
                       : 0.5;
          }
          return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        });
}
