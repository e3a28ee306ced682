# Benchmarks, one folder per area (bench/<area>/CMakeLists.txt); executables land in build/bin/.
file(GLOB MMCA_BENCH_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(file ${MMCA_BENCH_DIRS})
  get_filename_component(dir ${file} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
