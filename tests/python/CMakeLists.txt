# The Python module under Python's unittest, one ctest per file (they run in parallel):
# compile/diagnostics/verify against the CLI's JSON, the robot functions against published
# values, finite differences and each other, run() on the simulator.
if(NOT TARGET mmca_python)
  return()
endif()
foreach(name compile robot run analyses)
  add_test(NAME python:${name}
           COMMAND ${MMCA_PYTHON_EXECUTABLE} -m unittest -v test_${name}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python:${name} PROPERTIES ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MMCA_SOURCE_DIR=${PROJECT_SOURCE_DIR};MMCA_EXE=$<TARGET_FILE:mmca>;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 600)
endforeach()
