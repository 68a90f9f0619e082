# Mapping benchmarks: csqmi against liboctomap in the same process. Never part of ctest.
#   cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release && cmake --build build-bench --target bench_mapping
#   build-bench/bench/mapping/bench_mapping --csv mapping.csv --svg mapping.svg
if(NOT TARGET octomap)
  find_package(octomap QUIET)
endif()
if(NOT TARGET octomap)
  message(STATUS "bench/mapping: liboctomap not found, bench_mapping skipped")
  return()
endif()

add_executable(bench_mapping bench_mapping.cpp)
target_link_libraries(bench_mapping PRIVATE csqmi::mapping octomap)
target_compile_definitions(bench_mapping PRIVATE CSQMI_DATA_DIR="${CSQMI_DATA_DIR}")
target_compile_options(bench_mapping PRIVATE -Wall -Wextra)
# The synthetic room scene is shared with the OctoMap agreement test.
target_include_directories(bench_mapping PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
if(TARGET csqmi::io)
  # Real scans (office1.pcd, the two RGB-D sequences) need the PCD reader.
  target_link_libraries(bench_mapping PRIVATE csqmi::io)
  target_compile_definitions(bench_mapping PRIVATE CSQMI_BENCH_HAVE_IO=1)
endif()

# The same operations as Catch2 BENCHMARK cases (Catch2's estimator and outlier analysis).
if(TARGET Catch2::Catch2)
  add_executable(bench_mapping_catch bench_mapping_catch.cpp)
  target_link_libraries(bench_mapping_catch PRIVATE csqmi::mapping octomap Catch2::Catch2)
  target_include_directories(bench_mapping_catch PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endif()

# Whole-process comparison (scripts/bench_map_process.sh): the synthetic 640x480 scans as PCD
# files, and the PCL + liboctomap program that `csqmi map` is timed against.
add_executable(make_synthetic_pcds make_synthetic_pcds.cpp)
target_link_libraries(make_synthetic_pcds PRIVATE csqmi::core)
target_include_directories(make_synthetic_pcds PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
if(PCL_FOUND)
  add_executable(octomap_map_pcds octomap_map_pcds.cpp)
  target_link_libraries(octomap_map_pcds PRIVATE octomap ${PCL_LIBRARIES})
  target_include_directories(octomap_map_pcds SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_options(octomap_map_pcds PRIVATE -Wall -Wextra)
endif()

# bench_queries: OccupancyMap::probability() (checked, float logistic) vs findLogOdds() on 1 M-cell
# maps, same process. Needs only csqmi::mapping.
add_executable(bench_queries bench_queries.cpp)
target_link_libraries(bench_queries PRIVATE csqmi::mapping)
target_include_directories(bench_queries PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_options(bench_queries PRIVATE -Wall -Wextra)

# soak_map: 10,000 frames through the `csqmi map` pipeline, RSS next to the map's size every K
# frames (scripts/soak_map.sh; docs/reliability.md).
if(TARGET csqmi::io)
  add_executable(soak_map soak_map.cpp)
  target_link_libraries(soak_map PRIVATE csqmi::io csqmi::mapping)
  target_include_directories(soak_map PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_options(soak_map PRIVATE -Wall -Wextra)
endif()
