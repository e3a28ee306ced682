mmca_add_test_suite(sim_tests
  SOURCES
    test_arm_plant.cpp
    test_sim_interface.cpp
    test_estimator.cpp
    test_stay.cpp
    test_run_e2e.cpp
    $<TARGET_OBJECTS:mmca_alloc_counter>
    door_fixture.cpp
    test_door.cpp
    test_world.cpp
    test_behavior.cpp
  LIBS mmca::sim mmca::runtime mmca::robots mmca::compiler nlohmann_json::nlohmann_json)
add_dependencies(sim_tests mmca)
