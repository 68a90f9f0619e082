# One Catch2 binary per module, each linking only that module (plus what the test oracle needs).
add_library(csqmi_catch_main OBJECT support/catch_main.cpp)
target_link_libraries(csqmi_catch_main PUBLIC Catch2::Catch2)

set(CSQMI_DATA_DIR ${PROJECT_SOURCE_DIR}/data)
set(CSQMI_TEST_SUPPORT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/support)

function(csqmi_add_test_suite name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:csqmi_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CSQMI_TEST_SUPPORT_DIR})
  target_compile_definitions(${name} PRIVATE CSQMI_DATA_DIR="${CSQMI_DATA_DIR}")
  # One ctest entry per Catch2 test case; "-w NoTests" makes a filter that matches nothing fail
  # instead of passing silently.
  catch_discover_tests(${name} TEST_PREFIX "${name}: " EXTRA_ARGS -w NoTests
                       PROPERTIES TIMEOUT 600)
endfunction()

foreach(sub internal core mapping information io planning sim cli report)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
add_subdirectory(reliability)
