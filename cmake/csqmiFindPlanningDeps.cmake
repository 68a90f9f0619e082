# What csqmi::planning links privately: FCL (narrowphase collision) and OMPL (state spaces,
# nearest neighbours, path simplification, single-query planners).
# Debian 12 traps: OMPL 1.5.2 exports no target, only OMPL_INCLUDE_DIRS /
# OMPL_LIBRARIES, and its ompl.pc injects -std=c++14; make one INTERFACE IMPORTED target here.
if(NOT TARGET fcl)
  find_package(fcl REQUIRED)
endif()
if(NOT TARGET octomap)
  find_package(octomap REQUIRED)  # FCL's headers include octomap's
endif()
if(NOT TARGET ompl::ompl)
  find_package(ompl REQUIRED)
  add_library(ompl::ompl INTERFACE IMPORTED GLOBAL)
  set_target_properties(ompl::ompl PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}")
endif()
find_package(Boost REQUIRED)
