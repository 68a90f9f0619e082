find_package(OpenMP REQUIRED COMPONENTS CXX)  # the integrator's per-point pass and ray casting
csqmi_add_module(NAME mapping
  SOURCES src/occupancy.cpp src/occupancy_map.cpp src/scan_integrator.cpp src/map_stats.cpp
          src/map_file.cpp
  PUBLIC_DEPS csqmi::core
  PRIVATE_DEPS csqmi_internal Threads::Threads OpenMP::OpenMP_CXX)
