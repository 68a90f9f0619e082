include(csqmiFindPlanningDeps)
find_package(OpenMP REQUIRED COMPONENTS CXX)  # the ranking thread pool (built into g++)
# Sources are globbed while the module grows in parallel; CONFIGURE_DEPENDS re-globs on build.
file(GLOB CSQMI_PLANNING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
csqmi_add_module(NAME planning
  SOURCES ${CSQMI_PLANNING_SOURCES}
  PUBLIC_DEPS csqmi::information csqmi::mapping csqmi::core
  PRIVATE_DEPS csqmi_internal fcl ompl::ompl Boost::boost Threads::Threads OpenMP::OpenMP_CXX)
# The JSON configuration (src/config_json.cpp): nlohmann-json is header-only and private to that
# file, so it is not part of the exported interface.
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(csqmi_planning PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
