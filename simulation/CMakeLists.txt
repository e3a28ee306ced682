# mmca_simulation: the hybrid simulator of the IR (SUNDIALS CVODE with root finding on guard
# witness functions) and the sweep engine built on it.
add_library(mmca_simulation
  src/witness.cpp
  src/simulator.cpp
  src/run.cpp
  src/setup.cpp
  src/report.cpp
  src/svg.cpp)
add_library(mmca::simulation ALIAS mmca_simulation)
target_include_directories(mmca_simulation PUBLIC include)
target_link_libraries(mmca_simulation
  PUBLIC mmca_ir mmca_compiler
  PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense)
