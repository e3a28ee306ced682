# mmca::plot — SVG charts (lines, scatter, polygons, heat maps, axes, legends); standard library
# only, so every component can draw (reach projections, sweep maps, run traces, the report).
add_library(mmca_plot src/plot.cpp)
add_library(mmca::plot ALIAS mmca_plot)
target_include_directories(mmca_plot PUBLIC include)
target_link_libraries(mmca_plot PRIVATE mmca_ir)
