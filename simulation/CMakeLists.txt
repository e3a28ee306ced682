# mmca_simulation: the hybrid simulator of the IR (CVODE or Dormand–Prince; root finding on guard
# witness functions) and the sweep engine built on it (threads; MPI ranks when built with MPI).
add_library(mmca_simulation
  src/witness.cpp
  src/simulator.cpp
  src/cvode.cpp
  src/one_step.cpp
  src/dopri5.cpp
  src/rodas.cpp
  src/auto_switch.cpp
  src/run.cpp
  src/setup.cpp
  src/report.cpp
  src/svg.cpp
  src/sampling.cpp
  src/sweep.cpp
  src/summary.cpp
  src/compact.cpp
  src/mpi.cpp
  src/verify_pass.cpp)
add_library(mmca::simulation ALIAS mmca_simulation)
target_include_directories(mmca_simulation PUBLIC include)
target_link_libraries(mmca_simulation
  PUBLIC mmca_ir mmca_compiler mmca_analysis
  PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense)
find_package(Threads REQUIRED)
target_link_libraries(mmca_simulation PRIVATE Threads::Threads)

# MPI for sweeps over ranks (Debian libopenmpi-dev): on by default, used when found.
option(MMCA_WITH_MPI "Distribute sweeps over MPI ranks when MPI is found" ON)
if(MMCA_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    target_link_libraries(mmca_simulation PRIVATE MPI::MPI_CXX)
    target_compile_definitions(mmca_simulation PRIVATE MMCA_HAVE_MPI)
    message(STATUS "mmca_simulation: MPI sweeps (${MPI_CXX_LIBRARIES})")
  endif()
endif()
