# mmca::robots: the Puma 560, the Nomad XR4000 and their 9-DOF coupling (kinematics, inverse
# kinematics, dynamics). Depends on Eigen only. robots/sim (the simulator) and robots/lib (the
# robot library .mmca files) are separate and added by the top-level CMakeLists.txt.
add_library(mmca_robots
  src/arm_model.cpp
  src/puma560.cpp
  src/kinematics.cpp
  src/ik.cpp
  src/dynamics.cpp
  src/xr4000.cpp
  src/platform.cpp)
add_library(mmca::robots ALIAS mmca_robots)
target_include_directories(mmca_robots PUBLIC include)
target_link_libraries(mmca_robots PUBLIC Eigen3::Eigen)
target_compile_features(mmca_robots PUBLIC cxx_std_20)
