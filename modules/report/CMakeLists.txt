# csqmi::report: a self-contained HTML report of a run directory (csqmi explore / plan / compare).
# The page template and its JavaScript are the files in web/; three.js comes from npm through
# web/package-lock.json (npm ci, run by scripts/setup.sh, or here when node_modules is missing).
# Every asset is compiled into the library (cmake/csqmiEmbedAssets.cmake), so a report needs no
# file and no network at run time.
set(CSQMI_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
set(CSQMI_THREE_DIR ${CSQMI_WEB_DIR}/node_modules/three)
set(CSQMI_REPORT_ASSETS
    report.html=${CSQMI_WEB_DIR}/report.html
    common.js=${CSQMI_WEB_DIR}/common.js
    report.js=${CSQMI_WEB_DIR}/report.js
    report.css=${CSQMI_WEB_DIR}/report.css
    index.html=${CSQMI_WEB_DIR}/index.html
    index.js=${CSQMI_WEB_DIR}/index.js
    three.module.js=${CSQMI_THREE_DIR}/build/three.module.js
    three.core.js=${CSQMI_THREE_DIR}/build/three.core.js
    OrbitControls.js=${CSQMI_THREE_DIR}/examples/jsm/controls/OrbitControls.js
    three.package.json=${CSQMI_THREE_DIR}/package.json)
set(asset_files "")
foreach(item IN LISTS CSQMI_REPORT_ASSETS)
  string(REGEX REPLACE "^[^=]*=" "" path "${item}")
  list(APPEND asset_files ${path})
endforeach()
set(CSQMI_REPORT_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)
add_custom_command(
  OUTPUT ${CSQMI_REPORT_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${CSQMI_REPORT_ASSETS_CPP} "-DASSETS=${CSQMI_REPORT_ASSETS}"
          -P ${PROJECT_SOURCE_DIR}/cmake/csqmiEmbedAssets.cmake
  DEPENDS ${asset_files} ${PROJECT_SOURCE_DIR}/cmake/csqmiEmbedAssets.cmake
  COMMENT "Embedding the report's page template and three.js"
  VERBATIM)
# The embedded literals are long on purpose.
set_source_files_properties(${CSQMI_REPORT_ASSETS_CPP} PROPERTIES COMPILE_OPTIONS
                            "-Wno-overlength-strings;-Wno-pedantic")
find_package(nlohmann_json 3 REQUIRED)
csqmi_add_module(NAME report
  SOURCES src/report.cpp src/bundle.cpp ${CSQMI_REPORT_ASSETS_CPP}
  PUBLIC_DEPS csqmi::sim csqmi::mapping csqmi::core
  PRIVATE_DEPS csqmi::io ZLIB::ZLIB nlohmann_json::nlohmann_json)
target_include_directories(csqmi_report PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
