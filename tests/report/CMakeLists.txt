# The HTML run reports in a real browser: Debian's chromium (headless) driven by node --test
# scripts with puppeteer-core (web/test/). Oracle: `csqmi report --dump-counts`, computed in C++
# from map_history.bin, against what the page draws; the run's own CSV files for the candidates.
if(TARGET csqmi AND TARGET csqmi::report)
  add_test(NAME report_browser
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_report_browser.sh $<TARGET_FILE:csqmi>)
  set_tests_properties(report_browser PROPERTIES TIMEOUT 600 LABELS browser)
endif()
