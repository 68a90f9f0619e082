# The quick-start examples (docs/quickstart.md) as a project of their own, built against an
# INSTALLED csqmi, one executable per example:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<csqmi install prefix>
#   cmake --build build-examples
# scripts/test.sh builds them against build/install and runs each on the bundled data.
cmake_minimum_required(VERSION 3.16)
# C as well as C++: Debian's VTK, which PCL pulls in, needs MPI::MPI_C (map_pcl_clouds).
project(csqmi_examples LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Each component brings its csqmi dependencies (io and information bring mapping and core).
find_package(csqmi REQUIRED COMPONENTS mapping io information planning)

add_executable(map_sequence map_sequence.cpp)
target_link_libraries(map_sequence PRIVATE csqmi::io csqmi::mapping)

add_executable(query_map query_map.cpp)
target_link_libraries(query_map PRIVATE csqmi::io csqmi::mapping)

add_executable(save_load_export save_load_export.cpp)
target_link_libraries(save_load_export PRIVATE csqmi::io csqmi::mapping)

add_executable(score_poses score_poses.cpp)
target_link_libraries(score_poses PRIVATE csqmi::information csqmi::io)

add_executable(plan_step plan_step.cpp)
target_link_libraries(plan_step PRIVATE csqmi::planning csqmi::io)

# The PCL adapter (csqmi/mapping/pcl_adapter.hpp) is header-only: its user links PCL. On Debian 12
# find_package(PCL) needs MPI::MPI_C first (and C enabled above), else it fails with "The link
# interface of target VTK::mpi contains MPI::MPI_C but the target was not found".
find_package(MPI COMPONENTS C)
find_package(PCL 1.10 REQUIRED COMPONENTS common io)
add_executable(map_pcl_clouds map_pcl_clouds.cpp)
target_include_directories(map_pcl_clouds SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(map_pcl_clouds PRIVATE csqmi::mapping csqmi::io ${PCL_LIBRARIES})
