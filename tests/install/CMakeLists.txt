# The installed MMCA (install_test.sh) and its Debian packages (deb_test.sh). Both work in their
# own temporary directories; RUN_SERIAL keeps their installs from competing with other suites.
if(NOT TARGET mmca)
  return()
endif()
set(_python ${MMCA_PYTHON_EXECUTABLE})
if(NOT _python)
  set(_python /usr/bin/python3)
endif()
add_test(NAME install:prefix
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR} ${_python})
add_test(NAME install:deb COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(install:prefix install:deb PROPERTIES TIMEOUT 300)
