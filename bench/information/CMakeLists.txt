# Information benchmarks (Charrow et al. 2015, Fig. 6 and Sect. VI-B). Never part of ctest.
#   cmake -S . -B build-info-rel -DCMAKE_BUILD_TYPE=Release
#   cmake --build build-info-rel -j2 --target bench_information
#   build-info-rel/bench/information/bench_information --out DIR
add_executable(bench_information bench_information.cpp)
target_link_libraries(bench_information PRIVATE csqmi::information)
target_compile_definitions(bench_information PRIVATE CSQMI_DATA_DIR="${CSQMI_DATA_DIR}")
target_compile_options(bench_information PRIVATE -Wall -Wextra)
# The former traversal step loop, shared with tests/information (A/B baseline).
target_include_directories(bench_information PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
if(TARGET csqmi::io)
  # The real map (data/worlds/geb079.bt) needs csqmi::io's OctoMap import.
  target_link_libraries(bench_information PRIVATE csqmi::io)
  target_compile_definitions(bench_information PRIVATE CSQMI_BENCH_HAVE_IO=1)
endif()
