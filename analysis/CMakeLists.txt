# mmca::analysis — discrete checks, guard consistency (exact rational LP through CGAL, interval
# branch-and-prune and an Ipopt witness search for nonlinear guards), findings and the verify gate.
# CGAL lives in src/exact_lp.cpp only and Ipopt in src/ipopt_search.cpp only (slow headers).
file(GLOB MMCA_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/reach/*.cpp)
add_library(mmca_analysis ${MMCA_ANALYSIS_SOURCES})
add_library(mmca::analysis ALIAS mmca_analysis)
target_include_directories(mmca_analysis PUBLIC include)

find_library(MMCA_GMPXX_LIBRARY gmpxx REQUIRED)
find_library(MMCA_GMP_LIBRARY gmp REQUIRED)
# gmpxx.h shows in linear.hpp (Rational = mpq_class): GMP is a public dependency.
target_link_libraries(mmca_analysis
  PUBLIC mmca_ir mmca_dsl nlohmann_json::nlohmann_json Eigen3::Eigen ${MMCA_GMPXX_LIBRARY} ${MMCA_GMP_LIBRARY}
  PRIVATE CGAL::CGAL PkgConfig::IPOPT)
target_link_libraries(mmca_analysis PUBLIC mmca_compiler)
# CGAL's headers trip -Wshadow etc.; keep them out of our warnings (the flags stay on our code).
set_source_files_properties(src/exact_lp.cpp PROPERTIES COMPILE_OPTIONS "-Wno-shadow")
# The certificate's SHA-256 (src/certificate.cpp) is libsodium's.
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
target_link_libraries(mmca_analysis PRIVATE PkgConfig::SODIUM)
