# A project outside MMCA's tree, built against an installed MMCA: find_package(mmca CONFIG),
# one custom primitive registered, one spec run on the simulated robot (tests/install).
cmake_minimum_required(VERSION 3.25)
project(mmca_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(mmca 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mmca::compiler mmca::sim)
# The consumer is not installed next to bin/mmca: it names the robot library the package found.
target_compile_definitions(consumer PRIVATE CONSUMER_ROBOT_LIB="${mmca_ROBOT_LIB_DIR}")
