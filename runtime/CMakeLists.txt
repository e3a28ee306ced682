# mmca::runtime — the engine that runs compiled automata at a fixed rate against a registered
# interface: State/Primitive API, registries, model primitives, scheduler, trace, faults.
# Depends on the IR and Eigen only (plus the C++ thread library).
find_package(Threads REQUIRED)
file(GLOB MMCA_RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mmca_runtime ${MMCA_RUNTIME_SOURCES})
add_library(mmca::runtime ALIAS mmca_runtime)
target_include_directories(mmca_runtime PUBLIC include)
target_link_libraries(mmca_runtime PUBLIC mmca_ir Eigen3::Eigen Threads::Threads ${CMAKE_DL_LIBS})
