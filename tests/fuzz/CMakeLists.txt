# Fuzzing the front end (dsl + compiler + ir).
#
#   fuzz_frontend  libFuzzer target, only with -DMMCA_FUZZ=ON and clang (preset `fuzz`):
#                    cmake --preset fuzz && cmake --build --preset fuzz --target fuzz_frontend
#                    build-fuzz/bin/fuzz_frontend -dict=tests/fuzz/mmca.dict tests/fuzz/corpus
#   fuzz_replay    a ctest of the normal build: the corpus plus seeded mutations of the examples,
#                  the robot library and the golden samples, under ASan + UBSan.
#
# Both executables compile the library sources themselves, with their own instrumentation:
# the uninstrumented mmca_* libraries of the build cannot be linked into a sanitized binary.
file(GLOB MMCA_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/dsl/src/*.cpp
     ${PROJECT_SOURCE_DIR}/compiler/src/compiler/*.cpp
     ${PROJECT_SOURCE_DIR}/compiler/src/ir/*.cpp)

# The flags of a libFuzzer executable (preset `fuzz`) and of a replay executable under ASan +
# UBSan (ctest), and the sanitizers' environment for the replay's test.
function(mmca_libfuzzer target)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined
                                           -fno-sanitize-recover=all)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()
function(mmca_sanitize_replay target)
  target_compile_options(${target} PRIVATE -O1 -g -fno-omit-frame-pointer
                                           -fsanitize=address,undefined -fno-sanitize-recover=all)
  target_link_options(${target} PRIVATE -fsanitize=address,undefined)
endfunction()
set(MMCA_REPLAY_ENV
    "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
# mmca_replay_test(TARGET TIMEOUT ARGS...): the sanitized replay executable TARGET as a ctest.
function(mmca_replay_test target timeout)
  mmca_sanitize_replay(${target})
  add_test(NAME ${target} COMMAND ${target} ${ARGN})
  set_tests_properties(${target} PROPERTIES TIMEOUT ${timeout} ENVIRONMENT "${MMCA_REPLAY_ENV}")
endfunction()

# mmca_fuzz_executable(TARGET MAIN [RUN_ONE]): MAIN is the libFuzzer entry or the replay
# driver, RUN_ONE the target (default fuzz_target.cpp, the front end).
function(mmca_fuzz_executable target main)
  set(run_one fuzz_target.cpp)
  if(ARGC GREATER 2)
    set(run_one ${ARGV2})
  endif()
  add_executable(${target} ${main} ${run_one} ${MMCA_FUZZ_LIB_SOURCES})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/dsl/include
                                               ${PROJECT_SOURCE_DIR}/compiler/include)
  target_compile_definitions(${target} PRIVATE MMCA_ROBOT_LIB_DIR="${MMCA_ROBOT_LIB_DIR}")
  target_link_libraries(${target} PRIVATE nlohmann_json::nlohmann_json)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # gcc's flow analysis is noisy under sanitizers (false maybe-uninitialized in nlohmann-json).
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
endfunction()

if(MMCA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MMCA_FUZZ needs clang (libFuzzer): use the 'fuzz' preset")
  endif()
  mmca_fuzz_executable(fuzz_frontend fuzz_frontend.cpp)
  mmca_libfuzzer(fuzz_frontend)
endif()

if(MMCA_BUILD_TESTS)
  mmca_fuzz_executable(fuzz_replay replay_main.cpp)
  mmca_replay_test(fuzz_replay 300 --mutations 3000 --seed 20240601 --timeout-ms 5000
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus ${PROJECT_SOURCE_DIR}/examples
                   ${PROJECT_SOURCE_DIR}/robots/lib ${PROJECT_SOURCE_DIR}/tests/compiler/golden)
endif()

# The hardware protocol's message decoder (hardware/src/wire.cpp, standard library only), with
# the same two drivers: fuzz_wire (libFuzzer, preset `fuzz`) and fuzz_wire_replay (ctest, ASan +
# UBSan) over corpus_wire/ (one valid message of each type) and seeded mutations of it.
function(mmca_wire_fuzz_executable target main)
  add_executable(${target} ${main} fuzz_wire_target.cpp ${PROJECT_SOURCE_DIR}/hardware/src/wire.cpp)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/hardware/include)
endfunction()
if(MMCA_FUZZ)
  mmca_wire_fuzz_executable(fuzz_wire fuzz_frontend.cpp)
  mmca_libfuzzer(fuzz_wire)
endif()
if(MMCA_BUILD_TESTS)
  mmca_wire_fuzz_executable(fuzz_wire_replay replay_main.cpp)
  mmca_replay_test(fuzz_wire_replay 120 --mutations 20000 --seed 20261216 --timeout-ms 2000
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus_wire)
endif()

# The IR reader (compiler/src/ir: read_ir_text, validate, the expression library): fuzz_ir
# (libFuzzer, preset `fuzz`) and fuzz_ir_replay (ctest, ASan + UBSan) over corpus_ir/ (the
# examples compiled to IR) and seeded mutations of it.
if(MMCA_FUZZ)
  mmca_fuzz_executable(fuzz_ir fuzz_frontend.cpp fuzz_ir_target.cpp)
  mmca_libfuzzer(fuzz_ir)
endif()
if(MMCA_BUILD_TESTS)
  mmca_fuzz_executable(fuzz_ir_replay replay_main.cpp fuzz_ir_target.cpp)
  mmca_replay_test(fuzz_ir_replay 300 --mutations 3000 --seed 20261216 --timeout-ms 5000
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus_ir)
endif()

# The command line (tools/: every registered command's options, the validators): fuzz_cli_replay
# (ctest) parses fuzzed argv with the real driver in ParseOnly mode over corpus_cli/ (one
# argument per line) and seeded mutations of it. It links the build's mmca_commands objects and
# libraries as they are (not sanitized: instrumenting them would compile the whole tree twice).
if(MMCA_BUILD_TESTS)
  add_executable(fuzz_cli_replay replay_main.cpp fuzz_cli_target.cpp)
  target_link_libraries(fuzz_cli_replay PRIVATE mmca_commands)
  add_test(NAME fuzz_cli_replay
           COMMAND fuzz_cli_replay --mutations 3000 --seed 20261216 --timeout-ms 5000
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus_cli)
  set_tests_properties(fuzz_cli_replay PROPERTIES TIMEOUT 300
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
