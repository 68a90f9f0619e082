# Fuzz targets, one per parser (docs/fuzzing.md).
#  - CSQMI_BUILD_FUZZ=ON with clang: each target is a libFuzzer binary (-fsanitize=fuzzer; the
#    libraries are built with -fsanitize=fuzzer-no-link,address,undefined by scripts/fuzz.sh).
#  - Otherwise (the g++ Release and ASan/UBSan builds): each target is linked with replay_main.cpp
#    and registered as a ctest that feeds it every file of corpus/<name>/ (regressions/ included).
# Either way the ctest "fuzz_replay_<name>" replays the corpus.
set(CSQMI_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(CSQMI_FUZZ_LIBFUZZER OFF)
if(CSQMI_BUILD_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(CSQMI_FUZZ_LIBFUZZER ON)
endif()

function(csqmi_add_fuzz_target name)
  cmake_parse_arguments(F "" "" "LIBS;DEFINITIONS" ${ARGN})
  set(tgt fuzz_${name})
  if(CSQMI_FUZZ_LIBFUZZER)
    add_executable(${tgt} fuzz_${name}.cpp)
    target_compile_options(${tgt} PRIVATE -fsanitize=fuzzer)
    target_link_options(${tgt} PRIVATE -fsanitize=fuzzer)
    # libFuzzer runs the files it is given once; a directory would be a corpus to grow.
    set(replay_args -runs=0)
  else()
    add_executable(${tgt} fuzz_${name}.cpp replay_main.cpp)
    set(replay_args)
  endif()
  target_include_directories(${tgt} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${tgt} PRIVATE ${F_LIBS})
  if(F_DEFINITIONS)
    target_compile_definitions(${tgt} PRIVATE ${F_DEFINITIONS})
  endif()
  target_compile_options(${tgt} PRIVATE -Wall -Wextra)
  add_test(NAME fuzz_replay_${name} COMMAND ${tgt} ${replay_args} ${CSQMI_FUZZ_CORPUS}/${name})
  set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 300)
endfunction()

if(TARGET csqmi::io)
  csqmi_add_fuzz_target(pcd LIBS csqmi::io)
  csqmi_add_fuzz_target(tum LIBS csqmi::io DEFINITIONS
    CSQMI_FUZZ_PCD="${PROJECT_SOURCE_DIR}/data/sequences/slambook2_living_room/pcd_stride2/1.pcd")
  csqmi_add_fuzz_target(graph LIBS csqmi::io)
  csqmi_add_fuzz_target(octomap LIBS csqmi::io)
endif()
csqmi_add_fuzz_target(map_file LIBS csqmi::mapping)
if(TARGET csqmi_cli)
  csqmi_add_fuzz_target(options LIBS csqmi_cli)
endif()
if(TARGET csqmi::planning)
  # The planner's JSON configuration, read by the planning library (config_json.hpp).
  find_package(nlohmann_json 3 REQUIRED)
  csqmi_add_fuzz_target(plan_config LIBS csqmi::planning nlohmann_json::nlohmann_json)
endif()
if(TARGET csqmi::sim)
  csqmi_add_fuzz_target(world LIBS csqmi::sim)
endif()
