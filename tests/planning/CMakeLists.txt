file(GLOB CSQMI_PLANNING_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
csqmi_add_test_suite(test_planning
  SOURCES ${CSQMI_PLANNING_TESTS}
  LIBS csqmi::planning)
# test_collision_parts.cpp tests the collision checker's private parts (modules/planning/src).
target_include_directories(test_planning PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                 ${PROJECT_SOURCE_DIR}/modules/planning/src)
# Oracles: FCL's own fcl::OcTree / liboctomap for comparisons, OMPL's single-query planners.
target_link_libraries(test_planning PRIVATE fcl ompl::ompl octomap octomath)
if(TARGET csqmi::io)
  target_link_libraries(test_planning PRIVATE csqmi::io)
  target_compile_definitions(test_planning PRIVATE CSQMI_TEST_HAVE_IO=1)
endif()
