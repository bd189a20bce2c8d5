# `cmake --install build --prefix P`: the programs, the public headers, the libraries, the
# shipped kernels (linked into libflexkane_kernels, and their sources for programs that compile
# a kernel set themselves), the scenes, a CMake package and pkg-config files. Every path in the
# package is relative to its own location, so the prefix can be moved.
include(CMakePackageConfigHelpers)

set(FLEXKANE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/flexkane CACHE STRING
    "Where the CMake package goes, relative to the prefix")
set(FLEXKANE_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/flexkane)

# The exported targets are flexkane::<layer>.
set(_fk_export abi model_id core kernels runtime)
foreach(layer fe stability generator)
  if(TARGET flexkane_${layer})
    list(APPEND _fk_export ${layer})
  endif()
endforeach()
set(_fk_export_targets "")
# No <target>_EXPORTS define: nothing uses one, and without it a shared and a static build
# compile every source with the same command line (ccache hits across both).
foreach(layer IN LISTS _fk_export)
  set_target_properties(flexkane_${layer} PROPERTIES EXPORT_NAME ${layer} DEFINE_SYMBOL "")
  list(APPEND _fk_export_targets flexkane_${layer})
endforeach()

if(BUILD_SHARED_LIBS)
  # Two export sets, two components: runtime (everything but the generator; no GiNaC) and
  # generator (find_package(flexkane COMPONENTS generator) looks for GiNaC and CLN).
  list(REMOVE_ITEM _fk_export_targets flexkane_generator)
  install(TARGETS ${_fk_export_targets} EXPORT flexkaneTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT flexkaneTargets NAMESPACE flexkane:: DESTINATION ${FLEXKANE_INSTALL_CMAKEDIR})
  if(TARGET flexkane_generator)
    install(TARGETS flexkane_generator EXPORT flexkaneGeneratorTargets
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    install(EXPORT flexkaneGeneratorTargets NAMESPACE flexkane:: DESTINATION ${FLEXKANE_INSTALL_CMAKEDIR})
  endif()
else()
  # Static libraries would carry their private build-only dependencies into the package.
  message(STATUS "flexkane: BUILD_SHARED_LIBS is OFF: no CMake package or pkg-config file is installed")
endif()

install(TARGETS flexkane RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET flexkane-gen)
  # The on-demand kernel builder finds it beside the runtime library (runtime/src/install_layout.cpp).
  install(TARGETS flexkane-gen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# Public headers: the kernel ABI (C), the model identity, the runtime API, the FE reference, the stability sweeps,
# the generator (only when it is built).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/abi/include/ ${PROJECT_SOURCE_DIR}/runtime/include/ ${PROJECT_SOURCE_DIR}/model_id/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(layer fe stability)
  if(TARGET flexkane_${layer})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/runtime/${layer}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endforeach()
if(TARGET flexkane_generator)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/generator/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()

# The shipped kernel sets' sources (share/flexkane/kernels/<set>/fk_<model>.cpp) and the scenes.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/generated/ DESTINATION ${FLEXKANE_INSTALL_DATADIR}/kernels)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${FLEXKANE_INSTALL_DATADIR}/scenes)

if(BUILD_SHARED_LIBS)
  set(FLEXKANE_PACKAGE_HAS_GENERATOR OFF)
  if(TARGET flexkane_generator)
    set(FLEXKANE_PACKAGE_HAS_GENERATOR ON)
  endif()
  configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/flexkaneConfig.cmake.in
    ${CMAKE_BINARY_DIR}/flexkaneConfig.cmake INSTALL_DESTINATION ${FLEXKANE_INSTALL_CMAKEDIR}
    PATH_VARS FLEXKANE_INSTALL_DATADIR)
  write_basic_package_version_file(${CMAKE_BINARY_DIR}/flexkaneConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_BINARY_DIR}/flexkaneConfig.cmake ${CMAKE_BINARY_DIR}/flexkaneConfigVersion.cmake
    DESTINATION ${FLEXKANE_INSTALL_CMAKEDIR})

  # pkg-config: flexkane (the runtime API, the run front with the FE), flexkane-kernels (the ABI and
  # the shipped kernels, C-callable, libm only), flexkane-fe (the FE reference alone) and
  # flexkane-stability (the sweeps). Their prefix is found from the file's own place (${pcfiledir}).
  file(RELATIVE_PATH FLEXKANE_PCDIR_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
  string(REGEX REPLACE "/$" "" FLEXKANE_PCDIR_TO_PREFIX "${FLEXKANE_PCDIR_TO_PREFIX}")
  set(_fk_pc flexkane flexkane-kernels)
  foreach(layer fe stability)
    if(TARGET flexkane_${layer})
      list(APPEND _fk_pc flexkane-${layer})
    endif()
  endforeach()
  foreach(pc IN LISTS _fk_pc)
    configure_file(${CMAKE_CURRENT_LIST_DIR}/${pc}.pc.in ${CMAKE_BINARY_DIR}/${pc}.pc @ONLY)
    install(FILES ${CMAKE_BINARY_DIR}/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
  endforeach()
endif()
