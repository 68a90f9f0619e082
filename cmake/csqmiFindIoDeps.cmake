# What csqmi::io links privately (it is a shared library, so consumers need none of these).
if(NOT TARGET octomap)
  find_package(octomap REQUIRED)  # imported targets octomap, octomath
endif()
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
