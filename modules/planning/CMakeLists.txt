include(csqmiFindPlanningDeps)
find_package(OpenMP REQUIRED COMPONENTS CXX)  # the ranking thread pool (built into g++)
# Sources are globbed while the module grows in parallel; CONFIGURE_DEPENDS re-globs on build.
file(GLOB CSQMI_PLANNING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
csqmi_add_module(NAME planning
  SOURCES ${CSQMI_PLANNING_SOURCES}
  PUBLIC_DEPS csqmi::information csqmi::mapping csqmi::core
  PRIVATE_DEPS fcl ompl::ompl Boost::boost Threads::Threads OpenMP::OpenMP_CXX)
