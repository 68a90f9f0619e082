# Simulated-sensor and observable-mask benchmarks on the bundled building maps. Never part of ctest.
#   cmake --build build --target bench_sensor -j2
#   build/bench/sim/bench_sensor [--frames N] [--mask]
add_executable(bench_sensor bench_sensor.cpp)
target_link_libraries(bench_sensor PRIVATE csqmi::sim)
target_compile_definitions(bench_sensor PRIVATE CSQMI_DATA_DIR="${CSQMI_DATA_DIR}")
target_compile_options(bench_sensor PRIVATE -Wall -Wextra)

# Whole exploration runs: real-time factor and planning time per step, csqmi vs frontier.
#   build/bench/sim/bench_exploration [--world PATH] [--robot ground|aerial] [--seeds N]
add_executable(bench_exploration bench_exploration.cpp)
target_link_libraries(bench_exploration PRIVATE csqmi::sim)
target_compile_definitions(bench_exploration PRIVATE CSQMI_DATA_DIR="${CSQMI_DATA_DIR}")
target_compile_options(bench_exploration PRIVATE -Wall -Wextra)
