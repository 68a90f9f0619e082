# Reliability checks of the csqmi executable (docs/reliability.md): crash safety under SIGKILL and
# determinism across repeated runs and thread counts; the comparison step of the behaviour check.
if(TARGET csqmi)
  add_test(NAME reliability_determinism
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/determinism_test.sh $<TARGET_FILE:csqmi>
                   ${CSQMI_DATA_DIR})
  set_tests_properties(reliability_determinism PROPERTIES TIMEOUT 600)
  # A write that fails midway (file-size limit; as a full disk): error naming the file, earlier
  # outputs kept byte for byte, nothing partial left.
  add_test(NAME reliability_write_fail
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/write_fail_test.sh $<TARGET_FILE:csqmi>
                   ${CSQMI_DATA_DIR})
  set_tests_properties(reliability_write_fail PROPERTIES TIMEOUT 300)
  # Not in sanitizer builds: a SIGKILLed process gives a sanitizer no chance to report, and what is
  # tested (temporary, fsync, rename, directory fsync) is the same code in every build.
  if(NOT CSQMI_SANITIZE)
    add_test(NAME reliability_kill
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_test.sh $<TARGET_FILE:csqmi>
                     ${CSQMI_DATA_DIR} 50 20)
    # Timing-based (kill moments relative to an uncut run measured in the test): alone is steadier.
    set_tests_properties(reliability_kill PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  endif()
endif()

# The comparison step of behaviour_check.sh (the behaviour check of a restructuring; the check
# itself builds two commits and is run by hand, docs/reliability.md): hand-worked cases of every
# rule and of the wall-clock fields it removes (40 Python start-ups; 22 s at load average 15).
if(NOT CSQMI_SANITIZE)
  add_test(NAME reliability_behaviour_compare
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_behaviour_compare.py)
  set_tests_properties(reliability_behaviour_compare PROPERTIES TIMEOUT 120)
endif()

# The ThreadSanitizer suite (scripts/test.sh --tsan, in CI): one binary built from only the test
# sources that hold the threaded test cases, so the TSan build stays short. The same sources are
# part of the module suites in every other build.
if(CSQMI_SANITIZE STREQUAL "thread" AND TARGET csqmi::sim)
  set(T ${CMAKE_CURRENT_SOURCE_DIR}/..)
  csqmi_add_test_suite(test_threads
    SOURCES ${T}/mapping/test_map_seams.cpp ${T}/mapping/test_occupancy_map.cpp
            ${T}/mapping/test_scan_integrator.cpp
            ${T}/information/test_action_information.cpp ${T}/information/test_reward_surface.cpp
            ${T}/planning/test_collision.cpp ${T}/planning/test_planner.cpp
            ${T}/planning/test_roadmap.cpp
            ${T}/sim/test_exploration.cpp ${T}/sim/test_observable.cpp
            ${T}/io/test_sequence.cpp
    LIBS csqmi::sim csqmi::io fcl ompl::ompl octomap octomath ${PCL_LIBRARIES})
  target_include_directories(test_threads PRIVATE ${T}/mapping ${T}/information ${T}/planning
                                                  ${T}/sim ${T}/io)
  target_include_directories(test_threads SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(test_threads PRIVATE CSQMI_TEST_HAVE_IO=1)
endif()
