# mmca::hardware — the hardware protocol (wire.hpp: fixed-layout versioned messages), the hardware
# server (ZeroMQ ROUTER + CURVE + ZAP), the engine's network backend, CURVE keys, the built-in
# drivers. libzmq is Debian's (built with libsodium: CURVE available).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET GLOBAL libzmq)
file(GLOB MMCA_HARDWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mmca_hardware ${MMCA_HARDWARE_SOURCES})
add_library(mmca::hardware ALIAS mmca_hardware)
target_include_directories(mmca_hardware PUBLIC include)
target_link_libraries(mmca_hardware PUBLIC mmca_runtime PRIVATE mmca_sim mmca_analysis PkgConfig::ZMQ)
