add_executable(csqmi main.cpp options.cpp cmd_map.cpp cmd_info.cpp cmd_plan.cpp map_input.cpp
                     plan_config.cpp)
# Option parsing: Boost.Program_options (Boost is already a dependency); JSON: nlohmann-json.
find_package(Boost 1.71 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(csqmi PRIVATE csqmi::core csqmi::mapping csqmi::io csqmi::information
                                    csqmi::planning
                                    Boost::program_options nlohmann_json::nlohmann_json)
target_compile_options(csqmi PRIVATE -Wall -Wextra)
# The plotting scripts (matplotlib) that 'csqmi explore' and 'csqmi compare' run after writing data.
target_compile_definitions(csqmi PRIVATE CSQMI_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
if(TARGET csqmi::sim)
  # csqmi explore / csqmi compare (simulated exploration).
  target_sources(csqmi PRIVATE cmd_explore.cpp)
  target_link_libraries(csqmi PRIVATE csqmi::sim)
  target_compile_definitions(csqmi PRIVATE CSQMI_HAVE_SIM=1)
endif()
install(TARGETS csqmi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
