mmca_add_test_suite(hardware_tests
  SOURCES
    support.cpp
    test_wire.cpp
    test_server.cpp
    test_driver.cpp
    test_certificate.cpp
    test_monitor.cpp
    test_run_e2e.cpp
    $<TARGET_OBJECTS:mmca_alloc_counter>
  LIBS mmca::hardware mmca::sim mmca::runtime mmca::analysis nlohmann_json::nlohmann_json
       PkgConfig::ZMQ)
target_include_directories(hardware_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                  ${PROJECT_SOURCE_DIR}/tests/runtime
                                                  ${PROJECT_SOURCE_DIR}/tests/common)
add_dependencies(hardware_tests mmca test_driver_ok test_driver_bad_abi)
mmca_test_paths(hardware_tests MMCA_TEST_DRIVER_OK "$<TARGET_FILE:test_driver_ok>"
                MMCA_TEST_DRIVER_BAD_ABI "$<TARGET_FILE:test_driver_bad_abi>")

# Two driver libraries for load_driver_library: a good one and one built with another ABI
# version.
# Header-only use of the driver API (no static library linked into a shared object).
foreach(lib test_driver_ok test_driver_bad_abi)
  add_library(${lib} MODULE driver_lib.cpp)
  target_include_directories(${lib} PRIVATE
    $<TARGET_PROPERTY:mmca_runtime,INTERFACE_INCLUDE_DIRECTORIES>)
endforeach()
target_compile_definitions(test_driver_bad_abi PRIVATE MMCA_TEST_BAD_ABI=1)
