# The Python module's costs (bench/python/bench_python.py, docs/python.md): the peer is the C++
# loop a library user writes, compiled here as a small extension module so that both run in the
# same process on the same points.
if(TARGET csqmi_python)
  pybind11_add_module(csqmi_bench_peer MODULE bench_peer.cpp)
  set_target_properties(csqmi_bench_peer PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  target_link_libraries(csqmi_bench_peer PRIVATE csqmi::mapping)
endif()
