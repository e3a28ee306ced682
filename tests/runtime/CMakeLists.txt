mmca_add_test_suite(runtime_tests
  SOURCES
    test_model_primitive.cpp
    test_engine.cpp
    test_registry.cpp
    test_faults.cpp
    test_fault_events.cpp
    test_entry_range.cpp
    test_realtime.cpp
    test_support.cpp
    $<TARGET_OBJECTS:mmca_alloc_counter>
  LIBS mmca::runtime)
target_include_directories(runtime_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
