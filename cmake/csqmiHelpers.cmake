# csqmi_add_module(NAME <m> SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# Creates library csqmi_<m> with ALIAS csqmi::<m>, exported as csqmi::<m> in csqmi_<m>Targets.cmake.
function(csqmi_add_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(tgt csqmi_${M_NAME})
  add_library(${tgt} ${M_SOURCES})
  add_library(csqmi::${M_NAME} ALIAS ${tgt})
  set_target_properties(${tgt} PROPERTIES EXPORT_NAME ${M_NAME} OUTPUT_NAME csqmi_${M_NAME})
  target_include_directories(${tgt} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${tgt} PUBLIC cxx_std_17)
  target_compile_options(${tgt} PRIVATE -Wall -Wextra -Wpedantic)
  if(M_PUBLIC_DEPS)
    target_link_libraries(${tgt} PUBLIC ${M_PUBLIC_DEPS})
  endif()
  if(M_PRIVATE_DEPS)
    target_link_libraries(${tgt} PRIVATE ${M_PRIVATE_DEPS})
  endif()
  install(TARGETS ${tgt} EXPORT csqmi_${M_NAME}Targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT csqmi_${M_NAME}Targets NAMESPACE csqmi::
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/csqmi)
endfunction()
