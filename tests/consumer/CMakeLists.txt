# A user project that links only csqmi::mapping from an installed csqmi package.
# Built and run by scripts/test.sh against `cmake --install` output.
cmake_minimum_required(VERSION 3.16)
project(csqmi_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(csqmi REQUIRED COMPONENTS mapping)
if(TARGET csqmi::io OR TARGET csqmi::information)
  message(FATAL_ERROR "find_package(csqmi COMPONENTS mapping) pulled in more than mapping")
endif()
if(NOT TARGET csqmi::mapping OR NOT TARGET csqmi::core)
  message(FATAL_ERROR "csqmi::mapping (and its dependency csqmi::core) missing")
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE csqmi::mapping)
