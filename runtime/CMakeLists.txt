# Runtime layer: Eigen, GSL, toml++, nlohmann-json; never GiNaC.

# Scene data, load histories, result writing: shared by the modal runtime and the FE reference.
add_library(flexkane_core
  src/loads.cpp
  src/motion.cpp
  src/result.cpp
  src/scene_io.cpp
  src/charts.cpp
  src/progress.cpp
  src/interrupt.cpp
  src/sampling.cpp
  src/checksum.cpp
  src/process.cpp)
add_library(flexkane::core ALIAS flexkane_core)
target_include_directories(flexkane_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flexkane_core PUBLIC nlohmann_json::nlohmann_json flexkane_model_id
                      PRIVATE tomlplusplus::tomlplusplus flexkane_files flexkane_warnings flexkane_sanitize)
target_compile_features(flexkane_core PUBLIC cxx_std_20)

# The nonlinear finite-element reference (its own directory and target).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fe/CMakeLists.txt)
  add_subdirectory(fe)
endif()

# Modal runtime: mode families, modal integrals, kernel registry and on-demand kernels, GSL
# integration.
# The ABI header travels inside the runtime: on-demand kernels are compiled against it.
file(READ ${PROJECT_SOURCE_DIR}/abi/include/flexkane/kernel_abi.h FLEXKANE_ABI_HEADER_TEXT)
configure_file(abi_header_embedded.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/abi_header_embedded.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/abi/include/flexkane/kernel_abi.h)

# By layer, as GSL's odeiv2 reads: modes and their integrals; kernels (registry, cache, kernel
# sets on disk); systems (state layout, mass solve); steppers; the driver and the run front.
add_library(flexkane_runtime
  ${CMAKE_CURRENT_BINARY_DIR}/abi_header_embedded.cpp
  src/mode_family.cpp src/modal_integrals.cpp src/deformed_shape.cpp
  src/kernel_registry.cpp src/kernel_cache.cpp src/kernel_directory.cpp src/install_layout.cpp
  src/modal_system.cpp src/prescribed_system.cpp src/pinned_system.cpp
  src/driver.cpp src/sdirk.cpp src/generalized_alpha.cpp
  src/simulate.cpp src/run.cpp src/run_choice.cpp src/mode_selection.cpp src/mode_selection_method.cpp src/step_choice.cpp)
add_library(flexkane::runtime ALIAS flexkane_runtime)
# The two GSL step types name their own stage state alike (State, kMaxIterations, factorize):
# each is a translation unit of its own in a unity build.
set_source_files_properties(src/sdirk.cpp src/generalized_alpha.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(flexkane_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flexkane_runtime
  PUBLIC flexkane_core flexkane_kernels flexkane_model_id Eigen3::Eigen GSL::gsl
  PRIVATE flexkane_files flexkane_warnings flexkane_sanitize ${CMAKE_DL_LIBS})
# What the on-demand kernel builder needs to know about this build.
target_compile_definitions(flexkane_runtime PRIVATE
  FLEXKANE_CXX_COMPILER="${CMAKE_CXX_COMPILER}"
  FLEXKANE_VERSION="${PROJECT_VERSION}"
  # The generator is looked up relative to the installed library (src/install_layout.cpp).
  FLEXKANE_LIBDIR_TO_BINDIR="${FLEXKANE_LIBDIR_TO_BINDIR}")

# The run front (src/run.cpp) serves every method, the FE's too: the one FLEXKANE_HAVE_FE.
if(TARGET flexkane_fe)
  target_link_libraries(flexkane_runtime PUBLIC flexkane_fe)
  target_compile_definitions(flexkane_runtime PRIVATE FLEXKANE_HAVE_FE=1)
endif()

# Stability sweeps (paper Figs. 11-13): their own directory and target.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/stability/CMakeLists.txt)
  add_subdirectory(stability)
endif()

# Work against precision (needs the FE reference) and the paper reproduction.
if(TARGET flexkane_fe)
  add_subdirectory(work_precision)
endif()
# Linear models, eigen-analysis and Campbell diagrams (after the runtime and the FE).
add_subdirectory(linear)
add_subdirectory(paper)
add_subdirectory(plot)

add_subdirectory(cli)
