# Benchmarks: never part of ctest. Build Release and run the programs by hand (see docs/results.md).
set(CSQMI_DATA_DIR ${PROJECT_SOURCE_DIR}/data)
foreach(sub mapping information planning sim python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
