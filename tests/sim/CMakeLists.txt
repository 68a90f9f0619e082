# csqmi::sim tests. Oracles: closed-form scenes (walls at known distances), brute-force sampling and
# triangle-box tests, liboctomap (writes the .bt worlds), hand-enumerated poses.
file(GLOB CSQMI_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
csqmi_add_test_suite(test_sim
  SOURCES ${CSQMI_SIM_TESTS}
  LIBS csqmi::sim octomap octomath)
target_include_directories(test_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# csqmi explore / compare end to end (outputs, --log replay through csqmi map, determinism at 1
# and 2 threads, bad input).
if(TARGET csqmi)
  add_test(NAME cli_explore_compare
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_explore_cli.sh $<TARGET_FILE:csqmi>)
endif()
