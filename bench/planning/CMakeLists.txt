# Planning benchmarks: csqmi against its peers (FCL's own octree, ...) in the same process.
# Never part of ctest. Build Release and run by hand:
#   cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCSQMI_BUILD_BENCH=ON
#   cmake --build build --target bench_collision -j2 && build/bench/planning/bench_collision
if(NOT TARGET csqmi::planning)
  message(STATUS "bench/planning: csqmi::planning is not built, planning benchmarks skipped")
  return()
endif()
include(csqmiFindPlanningDeps)  # fcl, octomap (the peers)

# bench_collision: CollisionChecker::isValid (unknown = obstacle, optimistic) vs fcl::OcTree over
# an octomap copy of the same map, on geb079.bt and a synthetic office; isMotionValid.
if(TARGET csqmi::io)
  add_executable(bench_collision bench_collision.cpp)
  target_link_libraries(bench_collision PRIVATE csqmi::planning csqmi::io fcl octomap octomath)
  target_compile_definitions(bench_collision PRIVATE CSQMI_DATA_DIR="${CSQMI_DATA_DIR}")
  target_compile_options(bench_collision PRIVATE -Wall -Wextra)
  target_include_directories(bench_collision PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
else()
  message(STATUS "bench/planning: csqmi::io is not built, bench_collision skipped")
endif()

# bench_frontiers: FrontierTracker::update() after each 640x480 scan vs a full rebuild (same process).
add_executable(bench_frontiers bench_frontiers.cpp)
target_link_libraries(bench_frontiers PRIVATE csqmi::planning)
target_include_directories(bench_frontiers PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_options(bench_frontiers PRIVATE -Wall -Wextra)

# bench_roadmap: the roadmap's cold and warm planning steps with a charged isValid oracle on the
# analytic rooms world of its tests, 1 vs 2 threads.
add_executable(bench_roadmap bench_roadmap.cpp)
target_link_libraries(bench_roadmap PRIVATE csqmi::planning)
target_include_directories(bench_roadmap PRIVATE ${PROJECT_SOURCE_DIR}/tests/support
                                                 ${PROJECT_SOURCE_DIR}/tests/planning)
target_compile_options(bench_roadmap PRIVATE -Wall -Wextra)
