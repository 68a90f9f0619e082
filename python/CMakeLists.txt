# The Python module csqmi (docs/python.md): python/src/module.cpp (pybind11) is the compiled part
# csqmi._csqmi; python/csqmi/ holds the package's __init__.py, its type stubs and py.typed.
# In the build tree the package is assembled in <build>/python/csqmi, importable with
#   PYTHONPATH=<build>/python
# and installed into <prefix>/lib/python3/dist-packages/csqmi (Debian's layout).
set(CSQMI_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where the Python package csqmi is installed, relative to the prefix")
pybind11_add_module(csqmi_python MODULE src/module.cpp)
# Installed, the module finds csqmi's libraries relative to itself.
file(RELATIVE_PATH CSQMI_PYTHON_TO_LIBDIR
     /prefix/${CSQMI_PYTHON_INSTALL_DIR}/csqmi /prefix/${CMAKE_INSTALL_LIBDIR})
set_target_properties(csqmi_python PROPERTIES
  OUTPUT_NAME _csqmi
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/csqmi
  INSTALL_RPATH "$ORIGIN/${CSQMI_PYTHON_TO_LIBDIR}")
target_link_libraries(csqmi_python PRIVATE csqmi::sim csqmi::planning csqmi::io
                                           csqmi::information csqmi::mapping csqmi::core)
target_compile_options(csqmi_python PRIVATE -Wall -Wextra)

set(CSQMI_PYTHON_FILES __init__.py __init__.pyi _csqmi.pyi py.typed)
foreach(f ${CSQMI_PYTHON_FILES})
  configure_file(csqmi/${f} ${CMAKE_CURRENT_BINARY_DIR}/csqmi/${f} COPYONLY)
endforeach()
install(TARGETS csqmi_python LIBRARY DESTINATION ${CSQMI_PYTHON_INSTALL_DIR}/csqmi)
foreach(f ${CSQMI_PYTHON_FILES})
  install(FILES csqmi/${f} DESTINATION ${CSQMI_PYTHON_INSTALL_DIR}/csqmi)
endforeach()
