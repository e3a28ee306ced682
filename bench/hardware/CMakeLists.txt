# bench_hardware: round trip per cycle over loopback at 1 kHz (p50/p99/max) of the network
# backend against mmca hw-server (a null driver, and the sim driver) beside a bare ZeroMQ
# REQ/REP loop with the same payload sizes (plain and CURVE) in the same run; then the largest
# rate the backend sustains without overruns. A plain program that prints its table.
add_executable(bench_hardware bench_hardware.cpp)
target_link_libraries(bench_hardware PRIVATE mmca::hardware mmca::runtime PkgConfig::ZMQ)
