# The HTML run reports in a real browser: Debian's chromium (headless) driven by node --test
# scripts with puppeteer-core (web/test/). Oracle: `csqmi report --dump-counts`, computed in C++
# from map_history.bin, against what the page draws; the run's own CSV files for the candidates.
# test_report: the report library without a browser; an independent decoder of the page's data.
if(TARGET csqmi::report)
  find_package(nlohmann_json 3 REQUIRED)
  csqmi_add_test_suite(test_report SOURCES test_report.cpp
                       LIBS csqmi::report csqmi::sim ZLIB::ZLIB nlohmann_json::nlohmann_json)
endif()
if(TARGET csqmi AND TARGET csqmi::report)
  add_test(NAME report_browser
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_report_browser.sh $<TARGET_FILE:csqmi>)
  set_tests_properties(report_browser PROPERTIES TIMEOUT 600 LABELS browser)
endif()
