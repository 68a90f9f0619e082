cmake_minimum_required(VERSION 3.16)
# C is enabled on purpose: Debian's VTK (pulled in by PCL) needs MPI::MPI_C at configure time.
project(csqmi VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_SHARED_LIBS "Build csqmi modules as shared libraries" ON)
option(CSQMI_BUILD_TESTS "Build the Catch2 test suites" ON)
option(CSQMI_BUILD_BENCH "Build the benchmarks (never part of ctest)" ON)
option(CSQMI_BUILD_APPS "Build the csqmi command-line tool" ON)
option(CSQMI_WITH_IO "Build csqmi::io (needs PCL, OctoMap, libpng)" ON)
option(CSQMI_BUILD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; see scripts/fuzz.sh)" OFF)
set(CSQMI_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")

if(CSQMI_SANITIZE)
  add_compile_options(-fsanitize=${CSQMI_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${CSQMI_SANITIZE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(csqmiHelpers)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# Helpers the modules share, linked privately and never installed (modules/internal/CMakeLists.txt).
add_subdirectory(modules/internal)
add_subdirectory(modules/core)
add_subdirectory(modules/mapping)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/modules/information/CMakeLists.txt)
  add_subdirectory(modules/information)
endif()
option(CSQMI_WITH_PLANNING "Build csqmi::planning (needs FCL, OMPL)" ON)
if(CSQMI_WITH_PLANNING)
  add_subdirectory(modules/planning)
endif()
if(CSQMI_WITH_IO)
  include(csqmiFindIoDeps)  # octomap, PNG, ZLIB (private to csqmi::io)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/modules/io/CMakeLists.txt)
    add_subdirectory(modules/io)
  endif()
endif()

# Simulated exploration: needs every module (worlds are loaded through csqmi::io, clouds are PCL).
if(CSQMI_WITH_PLANNING AND CSQMI_WITH_IO AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/modules/sim/CMakeLists.txt)
  include(csqmiFindPcl)
  add_subdirectory(modules/sim)
endif()

# Run reports (csqmi report): need sim, and three.js from npm (web/package-lock.json), installed by
# scripts/setup.sh or here.
option(CSQMI_WITH_REPORT "Build csqmi::report (HTML run reports; three.js from npm)" ON)
if(CSQMI_WITH_REPORT AND TARGET csqmi::sim)
  include(csqmiFindWebDeps)
  if(CSQMI_WEB_DEPS_FOUND)
    add_subdirectory(modules/report)
  endif()
endif()

if(CSQMI_BUILD_APPS AND CSQMI_WITH_IO AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/apps/csqmi/CMakeLists.txt)
  add_subdirectory(apps/csqmi)
endif()

# Python bindings (python/, docs/python.md): ON by default when pybind11 and Python's development
# files are found. Configure with -DPython3_EXECUTABLE=/usr/bin/python3 so that the module is
# built for Debian's interpreter (which sees Debian's numpy and pytest).
if(TARGET csqmi::sim AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/python/CMakeLists.txt)
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  set(CSQMI_PYTHON_DEFAULT OFF)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
    if(pybind11_FOUND)
      set(CSQMI_PYTHON_DEFAULT ON)
    endif()
  endif()
  option(CSQMI_BUILD_PYTHON "Build the Python module csqmi (needs pybind11)" ${CSQMI_PYTHON_DEFAULT})
  if(CSQMI_BUILD_PYTHON)
    if(NOT pybind11_FOUND)
      find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
      find_package(pybind11 2.6 CONFIG REQUIRED)
    endif()
    add_subdirectory(python)
  endif()
endif()

if(CSQMI_BUILD_TESTS OR CSQMI_BUILD_BENCH)
  # PCL is an oracle for tests and a peer for benchmarks; the libraries do not link it.
  include(csqmiFindPcl)
endif()

if(CSQMI_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(CTest)
  include(Catch)
  add_subdirectory(tests)
endif()

# Fuzz targets: libFuzzer binaries with CSQMI_BUILD_FUZZ (clang), corpus replay tests otherwise.
if(CSQMI_BUILD_TESTS OR CSQMI_BUILD_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

if(CSQMI_BUILD_BENCH)
  find_package(Catch2 2 REQUIRED)
  add_subdirectory(bench)
endif()

# --- Package export: find_package(csqmi COMPONENTS mapping) ---
configure_package_config_file(cmake/csqmiConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/csqmiConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/csqmi)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/csqmiConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/csqmiConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/csqmiConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/csqmi)
