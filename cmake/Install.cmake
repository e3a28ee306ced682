# Installation, the exported CMake package, the pkg-config file and CPack (.deb), in one place.
# Included once at the end of the top-level CMakeLists.txt, when every target exists: it refers to
# the targets by name and works out what to export from them, so that the component CMakeLists
# stay as they are (a library added later is exported by the same rules).
#
# Layout (GNUInstallDirs):
#   bin/mmca                          the driver
#   include/mmca/<component>/...      the public headers of every exported library
#   lib/libmmca_<component>.a         the libraries (static, position independent)
#   lib/cmake/mmca/                   mmcaConfig.cmake, mmcaTargets.cmake: find_package(mmca CONFIG)
#   lib/pkgconfig/mmca.pc             pkg-config
#   share/mmca/lib/                   the robot library (found relative to bin/ at run time)
#   share/doc/mmca/                   the docs, examples/ under it
#
# Components: `runtime` (the driver, robot library, docs, Python module, editor support) and `dev`
# (headers, libraries, CMake package, pkg-config): the .deb packages mmca and libmmca-dev.
include(CMakePackageConfigHelpers)

# ---- the build tree mirrors the install layout: build/share/mmca/lib -> robots/lib ----------------
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/share/mmca)
if(NOT EXISTS ${PROJECT_BINARY_DIR}/share/mmca/lib)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/robots/lib ${PROJECT_BINARY_DIR}/share/mmca/lib SYMBOLIC
       COPY_ON_ERROR)
endif()

# ---- which libraries: every mmca_* library of the component folders --------------------------------
function(_mmca_collect_libraries dir out)
  set(found "")
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(t MATCHES "^mmca_" AND type MATCHES "^(STATIC|SHARED)_LIBRARY$")
      list(APPEND found ${t})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    if(NOT sub MATCHES "^${PROJECT_SOURCE_DIR}/(tests|bench)(/|$)")
      _mmca_collect_libraries(${sub} sub_found)
      list(APPEND found ${sub_found})
    endif()
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()
_mmca_collect_libraries(${PROJECT_SOURCE_DIR} MMCA_EXPORTED_LIBRARIES)

# ---- per library: relocatable include directories, its headers, the export name -----------------
set(_mmca_header_dirs "")
foreach(lib IN LISTS MMCA_EXPORTED_LIBRARIES)
  # The components declare `PUBLIC include` (an absolute source path); an exported target must
  # say where the headers are once installed instead.
  get_target_property(dirs ${lib} INTERFACE_INCLUDE_DIRECTORIES)
  set(wrapped "")
  foreach(d IN LISTS dirs)
    if(d MATCHES "^\\$<" OR NOT d MATCHES "^(${PROJECT_SOURCE_DIR}|${PROJECT_BINARY_DIR})/")
      list(APPEND wrapped "${d}")
    else()
      list(APPEND wrapped "$<BUILD_INTERFACE:${d}>")
      list(APPEND _mmca_header_dirs ${d})
    endif()
  endforeach()
  if(dirs)
    list(APPEND wrapped "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
    set_target_properties(${lib} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${wrapped}")
  endif()
  string(REGEX REPLACE "^mmca_" "" export_name ${lib})
  # Static libraries that a Python extension module (or a consumer's shared library) can link.
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${export_name} POSITION_INDEPENDENT_CODE ON)
endforeach()
list(REMOVE_DUPLICATES _mmca_header_dirs)

install(TARGETS ${MMCA_EXPORTED_LIBRARIES} EXPORT mmcaTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(d IN LISTS _mmca_header_dirs)
  install(DIRECTORY ${d}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h" PATTERN "*.def")
endforeach()

# ---- the driver, the robot library, docs, examples --------------------------------------------------
install(TARGETS mmca EXPORT mmcaTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/robots/lib/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mmca/lib
        COMPONENT runtime FILES_MATCHING PATTERN "*.mmca")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples
        COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/editors/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mmca/editors
        COMPONENT runtime)

# ---- dependencies of the exported targets: find_dependency lines, pkg-config terms ---------------
# Walks the link interfaces (static libraries carry their PRIVATE dependencies as LINK_ONLY) and
# maps every external dependency to how a consumer finds it. An unknown one is a warning: the
# install test then fails to configure its consumer, which says which.
set(_mmca_find_deps "")
set(_mmca_pc_requires "")
set(_mmca_pc_libs "")
foreach(lib IN LISTS MMCA_EXPORTED_LIBRARIES)
  get_target_property(links ${lib} INTERFACE_LINK_LIBRARIES)
  if(NOT links)
    continue()
  endif()
  foreach(dep IN LISTS links)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" dep "${dep}")
    if(dep IN_LIST MMCA_EXPORTED_LIBRARIES OR dep MATCHES "^mmca::")
      continue()
    elseif(dep MATCHES "^PkgConfig::(.+)$")
      set(module ${${CMAKE_MATCH_1}_MODULE_NAME})
      list(APPEND _mmca_find_deps
           "find_dependency(PkgConfig)\npkg_check_modules(${CMAKE_MATCH_1} REQUIRED IMPORTED_TARGET ${module})")
      list(APPEND _mmca_pc_requires ${module})
    elseif(dep MATCHES "^Eigen3::")
      list(APPEND _mmca_find_deps "find_dependency(Eigen3 3.4 NO_MODULE)")
      list(APPEND _mmca_pc_requires eigen3)
    elseif(dep MATCHES "^nlohmann_json::")
      list(APPEND _mmca_find_deps "find_dependency(nlohmann_json 3.10)")
      list(APPEND _mmca_pc_requires nlohmann_json)
    elseif(dep MATCHES "^Threads::")
      list(APPEND _mmca_find_deps "find_dependency(Threads)")
      list(APPEND _mmca_pc_libs -pthread)
    elseif(dep MATCHES "^SUNDIALS::(.+)$")
      list(APPEND _mmca_find_deps "find_dependency(SUNDIALS 6)")
      list(APPEND _mmca_pc_libs -lsundials_${CMAKE_MATCH_1})
    elseif(dep MATCHES "^CGAL::")
      list(APPEND _mmca_find_deps "find_dependency(CGAL 5.5)")
      list(APPEND _mmca_pc_requires mpfr gmp)
    elseif(dep MATCHES "^Boost::")
      list(APPEND _mmca_find_deps "find_dependency(Boost 1.74)")
    elseif(dep MATCHES "^MPI::")
      list(APPEND _mmca_find_deps "find_dependency(MPI)")
      list(APPEND _mmca_pc_requires mpi-cxx)
    elseif(dep MATCHES "^(cppzmq|libzmq)(-static)?$")
      list(APPEND _mmca_find_deps "find_dependency(cppzmq)")
      list(APPEND _mmca_pc_requires ${CMAKE_MATCH_1})
    elseif(dep MATCHES "^/.*/lib([^/]+)\\.(so|a)$")  # a find_library() result (GMP)
      list(APPEND _mmca_pc_libs -l${CMAKE_MATCH_1})
    elseif(CMAKE_DL_LIBS AND dep STREQUAL CMAKE_DL_LIBS)  # dlopen/dlsym (runtime's plugins)
      list(APPEND _mmca_pc_libs -l${dep})
    elseif(dep MATCHES "^-")
      list(APPEND _mmca_pc_libs ${dep})
    else()
      message(WARNING "cmake/Install.cmake: ${lib} links '${dep}': no rule to find it from the "
                      "installed package (add one)")
    endif()
  endforeach()
endforeach()
foreach(v _mmca_find_deps _mmca_pc_requires _mmca_pc_libs)
  list(REMOVE_DUPLICATES ${v})
endforeach()
list(JOIN _mmca_find_deps "\n" MMCA_FIND_DEPENDENCIES)
list(JOIN _mmca_pc_requires " " MMCA_PC_REQUIRES)
list(JOIN _mmca_pc_libs " " MMCA_PC_LIBS)

# ---- the CMake package -------------------------------------------------------------------------
set(MMCA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mmca)
install(EXPORT mmcaTargets NAMESPACE mmca:: DESTINATION ${MMCA_CMAKE_DIR} COMPONENT dev)
set(MMCA_INSTALL_ROBOT_LIB_DIR ${CMAKE_INSTALL_DATADIR}/mmca/lib)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/mmcaConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/cmake/mmcaConfig.cmake
                              INSTALL_DESTINATION ${MMCA_CMAKE_DIR}
                              PATH_VARS MMCA_INSTALL_ROBOT_LIB_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/mmcaConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/mmcaConfig.cmake
              ${PROJECT_BINARY_DIR}/cmake/mmcaConfigVersion.cmake
        DESTINATION ${MMCA_CMAKE_DIR} COMPONENT dev)

# ---- pkg-config: libraries in link order (a component after the ones it uses, so reversed) ------
set(_mmca_pc_own "")
foreach(lib IN LISTS MMCA_EXPORTED_LIBRARIES)
  list(PREPEND _mmca_pc_own -l${lib})
endforeach()
list(JOIN _mmca_pc_own " " MMCA_PC_OWN_LIBS)
get_target_property(_mmca_defs mmca_analysis INTERFACE_COMPILE_DEFINITIONS)
set(MMCA_PC_CFLAGS "")
if(_mmca_defs)
  foreach(d IN LISTS _mmca_defs)
    string(APPEND MMCA_PC_CFLAGS " -D${d}")
  endforeach()
endif()
file(RELATIVE_PATH MMCA_PC_PREFIX_FROM_PCDIR /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
configure_file(${CMAKE_CURRENT_LIST_DIR}/mmca.pc.in ${PROJECT_BINARY_DIR}/cmake/mmca.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/cmake/mmca.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
        COMPONENT dev)

# ---- CPack: two Debian packages -----------------------------------------------------------------
set(CPACK_PACKAGE_NAME mmca)
set(CPACK_PACKAGE_VENDOR "MMCA")
set(CPACK_PACKAGE_CONTACT "MMCA maintainers <mmca@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # dpkg-shlibdeps: the shared libraries the binaries use
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME mmca)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "python3-numpy, python3-matplotlib")
if(MMCA_PYTHON_VERSION)  # the extension module is built for this Python's ABI (python/)
  string(REGEX REPLACE "^3\\.([0-9]+)$" "\\1" _minor ${MMCA_PYTHON_VERSION})
  math(EXPR _next "${_minor} + 1")
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "python3 (>= ${MMCA_PYTHON_VERSION}), python3 (<< 3.${_next})")
endif()
set(CPACK_DEBIAN_DEV_PACKAGE_NAME libmmca-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
# What find_package(mmca) and pkg-config need on the consumer's machine (headers, static libs'
# dependencies); mmca itself is the first.
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "mmca (= ${PROJECT_VERSION}), libeigen3-dev (>= 3.4), nlohmann-json3-dev (>= 3.10), libsundials-dev (>= 6), libcgal-dev (>= 5.5), libboost-dev (>= 1.74), libgmp-dev, libmpfr-dev, coinor-libipopt-dev, pkg-config")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION
    "the mmca driver, the robot library, docs and examples, the Python module")
set(CPACK_COMPONENT_DEV_DESCRIPTION
    "headers, static libraries, CMake package (find_package(mmca)) and pkg-config file")
include(CPack)
