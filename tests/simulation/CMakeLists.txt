mmca_add_test_suite(simulation_tests
  SOURCES
    test_simulator.cpp
    test_events.cpp
    test_cli.cpp
    test_sweep.cpp
    test_sweep_mpi.cpp
    test_rebind.cpp
    test_verify_pass.cpp
    test_robot_sweep.cpp
    test_reach_crosscheck.cpp
    test_sampled.cpp
    test_integrators.cpp
    test_rodas.cpp
    test_fault_event.cpp
    test_door_sweep.cpp
    test_entry_range.cpp
    test_scipy_door.cpp
    $<TARGET_OBJECTS:mmca_alloc_counter>
  LIBS mmca::simulation mmca::compiler mmca::analysis mmca::runtime)
target_include_directories(simulation_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(simulation_tests PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(simulation_tests mmca)
# The robot sweep's MPI failure test is hidden from catch_discover_tests ([.]) and registered
# here with a TIMEOUT of its own: the guard against ranks that hang in the gather (ctest kills
# the test and its processes at the limit; a good run takes ~5 s, ~30 s at load 10).
set(robot_mpi_case "robot sweep under mpirun: an out-of-range speed on one rank ends the run")
add_test(NAME "simulation_tests:${robot_mpi_case}" COMMAND simulation_tests "${robot_mpi_case}")
set_tests_properties("simulation_tests:${robot_mpi_case}" PROPERTIES TIMEOUT 120)
