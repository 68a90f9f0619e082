# Simulated-sensor and observable-mask benchmarks on the bundled building maps. Never part of ctest.
#   cmake --build build --target bench_sensor -j2
#   build/bench/sim/bench_sensor [--frames N] [--mask]
add_executable(bench_sensor bench_sensor.cpp)
target_link_libraries(bench_sensor PRIVATE csqmi::sim)
target_compile_definitions(bench_sensor PRIVATE CSQMI_DATA_DIR="${CSQMI_DATA_DIR}")
target_compile_options(bench_sensor PRIVATE -Wall -Wextra)
