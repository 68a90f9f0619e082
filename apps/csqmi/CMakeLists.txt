add_executable(csqmi main.cpp options.cpp cmd_map.cpp cmd_info.cpp)
target_link_libraries(csqmi PRIVATE csqmi::core csqmi::mapping csqmi::io csqmi::information)
target_compile_options(csqmi PRIVATE -Wall -Wextra)
install(TARGETS csqmi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
