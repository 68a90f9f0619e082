# Reliability checks of the csqmi executable (docs/reliability.md): crash safety under SIGKILL and
# determinism across repeated runs and thread counts.
if(TARGET csqmi)
  add_test(NAME reliability_determinism
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/determinism_test.sh $<TARGET_FILE:csqmi>
                   ${CSQMI_DATA_DIR})
  set_tests_properties(reliability_determinism PROPERTIES TIMEOUT 600)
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
