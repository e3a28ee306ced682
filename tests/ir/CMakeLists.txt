mmca_add_test_suite(ir_tests
  SOURCES
    test_units.cpp
    test_print.cpp
    test_compiled.cpp
    test_alloc.cpp
    test_json.cpp
    test_derivative.cpp
    test_interval.cpp
    test_affine.cpp
    test_program.cpp
    test_text.cpp
    test_nary.cpp
    test_expr_block.cpp
    $<TARGET_OBJECTS:mmca_alloc_counter>
  LIBS mmca::ir nlohmann_json::nlohmann_json)
target_include_directories(ir_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
