# report_tests: the page (sections, "not computed" notes, no external request), the trace
# reader, the graph's ids and links, `mmca report` end to end, and headless Chromium rendering
# the page (skipped with a message where /usr/bin/chromium is missing).
mmca_add_test_suite(report_tests
  SOURCES test_page.cpp test_cli.cpp test_live.cpp test_results.cpp
  LIBS mmca::report Boost::headers)
target_include_directories(report_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/plot)
add_dependencies(report_tests mmca)
