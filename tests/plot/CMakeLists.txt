# plot_tests: ticks and colours against hand-computed and published (matplotlib) values; every
# chart kind parsed back as XML, data coordinates recovered from the rendered tick positions.
mmca_add_test_suite(plot_tests
  SOURCES test_plot.cpp
  LIBS mmca::plot)
target_include_directories(plot_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
