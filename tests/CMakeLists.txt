# Tests by kind, as ctest labels: unit, golden, integration, slow.
find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# flexkane_test(NAME LABEL SOURCES... [LIBS ...]): one executable and ctest entry per file.
function(flexkane_test name label)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${T_LIBS} flexkane_warnings flexkane_sanitize)
  target_compile_features(${name} PRIVATE cxx_std_20)
  target_compile_definitions(${name} PRIVATE FLEXKANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             FLEXKANE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS ${label})
endfunction()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fe/CMakeLists.txt)
  add_subdirectory(fe)
endif()

# The hand-written implementation of the paper's Eqs. 27-31 (an independent check and a
# benchmark baseline).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/reference/CMakeLists.txt)
  add_subdirectory(reference)
endif()

# ---- unit
# Functions of about a screen (the developers' guide; issue 29 Checks): no hand-written function in
# runtime/, generator/, python/, model_id/ or abi/ longer than 100 lines (scripts/long_functions.py;
# its allow-list, for tables and data only, is in the script). The scanner's own examples first.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME test_long_functions_scanner COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/long_functions.py --self-test)
  add_test(NAME test_long_functions
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/long_functions.py --max 100 ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_long_functions_scanner test_long_functions PROPERTIES LABELS unit)
endif()
flexkane_test(test_modes unit SOURCES unit/test_modes.cpp LIBS flexkane_runtime)
flexkane_test(test_static_correction unit SOURCES unit/test_static_correction.cpp LIBS flexkane_runtime)
flexkane_test(test_kernel_structure unit SOURCES unit/test_kernel_structure.cpp LIBS flexkane_runtime)
flexkane_test(test_scene_io unit SOURCES unit/test_scene_io.cpp LIBS flexkane_core)
# The scene reader against mutants of tests/fuzz/corpus/ (issue 13).
flexkane_test(test_scene_fuzz unit SOURCES unit/test_scene_fuzz.cpp LIBS flexkane_core)
flexkane_test(test_linear_limits unit SOURCES unit/test_linear_limits.cpp LIBS flexkane_runtime)
flexkane_test(test_modal_system unit SOURCES unit/test_modal_system.cpp LIBS flexkane_runtime)
# The one run front: every method, a linked kernel set, the public M(q) and f (issues 28, 29).
flexkane_test(test_run_front unit SOURCES unit/test_run_front.cpp LIBS flexkane_runtime)
target_include_directories(test_run_front PRIVATE ${PROJECT_SOURCE_DIR}/generated/present_2x3_TRn
                                                  ${PROJECT_SOURCE_DIR}/generated/nonlinear_2x3_TRn)
flexkane_test(test_document unit SOURCES unit/test_document.cpp LIBS flexkane_paper)
if(TARGET flexkane_work_precision)
  # fastest.md's tables: cheapest modal against cheapest FE per accuracy level (issue 25 Targets).
  flexkane_test(test_work_precision unit SOURCES unit/test_work_precision.cpp LIBS flexkane_work_precision)
endif()
flexkane_test(test_model_id unit SOURCES unit/test_model_id.cpp LIBS flexkane_runtime)
flexkane_test(test_kernel_status unit SOURCES unit/test_kernel_status.cpp LIBS flexkane_runtime)
flexkane_test(test_driver unit SOURCES unit/test_driver.cpp LIBS flexkane_runtime)
flexkane_test(test_sdirk unit SOURCES unit/test_sdirk.cpp LIBS flexkane_runtime)
flexkane_test(test_generalized_alpha unit SOURCES unit/test_generalized_alpha.cpp LIBS flexkane_runtime)
# The command line's one mapping of exceptions to exit statuses (runtime/cli/exit_status.hpp).
flexkane_test(test_exit_status unit SOURCES unit/test_exit_status.cpp ${PROJECT_SOURCE_DIR}/runtime/cli/exit_status.cpp
              LIBS flexkane_runtime)
target_include_directories(test_exit_status PRIVATE ${PROJECT_SOURCE_DIR}/runtime/cli)
flexkane_test(test_prescribed_motion unit SOURCES unit/test_prescribed_motion.cpp LIBS flexkane_runtime)
if(TARGET flexkane-gen)  # the high-spin frequencies need a mode set made on demand
  target_compile_definitions(test_prescribed_motion PRIVATE FLEXKANE_GEN_EXE="$<TARGET_FILE:flexkane-gen>")
  add_dependencies(test_prescribed_motion flexkane-gen)
endif()
if(FLEXKANE_WITH_GENERATOR)
  flexkane_test(test_derivation unit SOURCES unit/test_derivation.cpp LIBS flexkane_generator)
  # The tip body's and gravity's terms (issue 27, docs/systems.md).
  flexkane_test(test_systems_derivation unit SOURCES unit/test_systems_derivation.cpp LIBS flexkane_generator)
  # Damping's dissipation function (issue 27, docs/damping.md); damped kernels made on demand.
  flexkane_test(test_damping_derivation unit SOURCES unit/test_damping_derivation.cpp LIBS flexkane_generator flexkane_runtime)
  if(TARGET flexkane-gen)
    target_compile_definitions(test_damping_derivation PRIVATE FLEXKANE_GEN_EXE="$<TARGET_FILE:flexkane-gen>")
    add_dependencies(test_damping_derivation flexkane-gen)
  endif()
  flexkane_test(test_kernels_vs_ginac unit SOURCES unit/test_kernels_vs_ginac.cpp LIBS flexkane_generator flexkane_runtime)
  flexkane_test(test_field_derivation unit SOURCES unit/test_field_derivation.cpp LIBS flexkane_generator)
  flexkane_test(test_field_kernels unit SOURCES unit/test_field_kernels.cpp LIBS flexkane_generator flexkane_runtime)
  # Damping in the field models (issue 27, docs/damping.md): against an independent dissipation function.
  flexkane_test(test_field_damping unit SOURCES unit/test_field_damping.cpp LIBS flexkane_generator flexkane_runtime)
  # The loop form of the matrix-vector parts against the straight-line form (issue 12).
  flexkane_test(test_kernel_loops unit SOURCES unit/test_kernel_loops.cpp LIBS flexkane_generator flexkane_runtime)
  string(REPLACE ";" "," _fk_models_csv "${FLEXKANE_SHIPPED_MODELS}")
  flexkane_test(test_kernel_sharing unit SOURCES unit/test_kernel_sharing.cpp LIBS flexkane_generator)
  target_compile_definitions(test_kernel_sharing PRIVATE "FLEXKANE_SHIPPED_MODELS=\"${_fk_models_csv}\"")
  # ---- golden
  flexkane_test(test_golden golden SOURCES golden/test_golden.cpp LIBS flexkane_generator)
  target_compile_definitions(test_golden PRIVATE "FLEXKANE_SHIPPED_MODELS=\"${_fk_models_csv}\"")
endif()

# ---- integration (the command line and whole runs)
flexkane_test(test_shipped_scenes integration SOURCES integration/test_shipped_scenes.cpp LIBS flexkane_core)
flexkane_test(test_cli integration SOURCES integration/test_cli.cpp LIBS flexkane_core)
target_compile_definitions(test_cli PRIVATE FLEXKANE_EXE="$<TARGET_FILE:flexkane>")
add_dependencies(test_cli flexkane)
# Bad input of every scene key and flag, against the binary (issue 13).
flexkane_test(test_bad_input integration SOURCES integration/test_bad_input.cpp)
target_compile_definitions(test_bad_input PRIVATE FLEXKANE_EXE="$<TARGET_FILE:flexkane>")
add_dependencies(test_bad_input flexkane)
# The README's and docs/results.md's figures against runs (issue 30).
flexkane_test(test_readme_numbers integration SOURCES integration/test_readme_numbers.cpp)
target_compile_definitions(test_readme_numbers PRIVATE FLEXKANE_EXE="$<TARGET_FILE:flexkane>")
add_dependencies(test_readme_numbers flexkane)
flexkane_test(test_physics integration SOURCES integration/test_physics.cpp LIBS flexkane_runtime)
flexkane_test(test_dense_output integration SOURCES integration/test_dense_output.cpp LIBS flexkane_runtime flexkane_fe)
flexkane_test(test_stepper_choice integration SOURCES integration/test_stepper_choice.cpp LIBS flexkane_runtime)
flexkane_test(test_mode_selection integration SOURCES integration/test_mode_selection.cpp LIBS flexkane_runtime)
flexkane_test(test_fixed_step_choice integration SOURCES integration/test_fixed_step_choice.cpp
              LIBS flexkane_runtime flexkane_fe)
flexkane_test(test_method_auto integration SOURCES integration/test_method_auto.cpp LIBS flexkane_runtime flexkane_fe)
flexkane_test(test_condensed_stretch integration SOURCES integration/test_condensed_stretch.cpp LIBS flexkane_runtime)
flexkane_test(test_modal_spectrum integration SOURCES integration/test_modal_spectrum.cpp LIBS flexkane_runtime)
flexkane_test(test_field_physics integration SOURCES integration/test_field_physics.cpp LIBS flexkane_runtime)
flexkane_test(test_generalized_alpha_runs integration SOURCES integration/test_generalized_alpha_runs.cpp
              LIBS flexkane_runtime)
flexkane_test(test_field_vs_fe integration SOURCES integration/test_field_vs_fe.cpp LIBS flexkane_runtime flexkane_fe)
if(FLEXKANE_WITH_GENERATOR)  # the consistent model's modal form against its quadrature kernels (issue 11)
  flexkane_test(test_field_modal integration SOURCES integration/test_field_modal.cpp LIBS flexkane_generator flexkane_runtime)
  target_compile_definitions(test_field_modal PRIVATE FLEXKANE_GEN_EXE="$<TARGET_FILE:flexkane-gen>")
  add_dependencies(test_field_modal flexkane-gen)
endif()
# Pinned root, gravity, tip body against physics and the FE (issue 27).
flexkane_test(test_systems integration SOURCES integration/test_systems.cpp LIBS flexkane_runtime flexkane_fe)
# Distributed loads against their power, the foreshortening's stiffness, statics and the FE (issue 27).
# Damping (issue 27, docs/damping.md): dissipation rate, log decrement, the FE's Kelvin-Voigt.
flexkane_test(test_damping integration SOURCES integration/test_damping.cpp LIBS flexkane_runtime flexkane_fe)
# Damping and taper together (issue 27): modal ratios from the tapered K_kk, Kelvin-Voigt against the FE.
flexkane_test(test_damping_taper integration SOURCES integration/test_damping_taper.cpp LIBS flexkane_runtime flexkane_fe)
# Damping in the field models (issue 27): against the FE's Kelvin-Voigt, and the modal ratios' decay.
flexkane_test(test_field_damping_runs integration SOURCES integration/test_field_damping_runs.cpp LIBS flexkane_runtime flexkane_fe)
flexkane_test(test_systems_loads integration SOURCES integration/test_systems_loads.cpp LIBS flexkane_runtime flexkane_fe)
# The field models with gravity, a pinned root and a hub, against physics and the FE (issue 27).
flexkane_test(test_field_systems integration SOURCES integration/test_field_systems.cpp LIBS flexkane_runtime flexkane_fe)
flexkane_test(test_nonlinear_vs_fe integration SOURCES integration/test_nonlinear_vs_fe.cpp LIBS flexkane_runtime flexkane_fe)
flexkane_test(test_static_correction_runs integration SOURCES integration/test_static_correction_runs.cpp LIBS flexkane_runtime flexkane_fe)
flexkane_test(test_spinup integration SOURCES integration/test_spinup.cpp LIBS flexkane_runtime flexkane_fe)
target_compile_definitions(test_spinup PRIVATE FLEXKANE_EXE="$<TARGET_FILE:flexkane>")
add_dependencies(test_spinup flexkane)

# The Python module and the installed package (issue 14).
add_subdirectory(install)

# Stability sweeps (issue 6).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/stability/CMakeLists.txt)
  add_subdirectory(stability)
endif()

flexkane_test(test_plot integration SOURCES integration/test_plot.cpp LIBS flexkane_plot)
target_compile_definitions(test_plot PRIVATE FLEXKANE_EXE="$<TARGET_FILE:flexkane>")
add_dependencies(test_plot flexkane)

flexkane_test(test_progress integration SOURCES integration/test_progress.cpp LIBS flexkane_core)
target_compile_definitions(test_progress PRIVATE FLEXKANE_EXE="$<TARGET_FILE:flexkane>")
add_dependencies(test_progress flexkane)

flexkane_test(test_paper integration SOURCES integration/test_paper.cpp)
target_compile_definitions(test_paper PRIVATE FLEXKANE_EXE="$<TARGET_FILE:flexkane>")
add_dependencies(test_paper flexkane)

# The hot path allocates nothing: the runtime's system compiled again with Eigen's
# no-malloc guard (assertions on).
flexkane_test(test_no_alloc unit SOURCES unit/test_no_alloc.cpp
  ${PROJECT_SOURCE_DIR}/runtime/src/modal_system.cpp ${PROJECT_SOURCE_DIR}/runtime/src/modal_integrals.cpp
  ${PROJECT_SOURCE_DIR}/runtime/src/mode_family.cpp ${PROJECT_SOURCE_DIR}/runtime/src/loads.cpp ${PROJECT_SOURCE_DIR}/runtime/src/motion.cpp
  ${PROJECT_SOURCE_DIR}/runtime/src/kernel_registry.cpp
  LIBS flexkane_kernels flexkane_model_id Eigen3::Eigen GSL::gsl)
target_include_directories(test_no_alloc PRIVATE ${PROJECT_SOURCE_DIR}/runtime/include)
target_compile_definitions(test_no_alloc PRIVATE EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(test_no_alloc PRIVATE -UNDEBUG)
# Its counting operator new stays in a file of its own (in one unit with the runtime GCC would
# warn that the malloc it returns is freed by the runtime's delete).
set_target_properties(test_no_alloc PROPERTIES UNITY_BUILD OFF)
# A whole run allocates only its history rows per output sample (issue 25 item 4).
flexkane_test(test_no_alloc_run unit SOURCES unit/test_no_alloc_run.cpp LIBS flexkane_runtime)
set_target_properties(test_no_alloc_run PROPERTIES UNITY_BUILD OFF)

# The kernel cache heals itself and its key follows the generator (issue 13).
if(TARGET flexkane-gen)
  flexkane_test(test_kernel_cache integration SOURCES integration/test_kernel_cache.cpp LIBS flexkane_runtime)
  target_compile_definitions(test_kernel_cache PRIVATE FLEXKANE_EXE="$<TARGET_FILE:flexkane>"
                             FLEXKANE_GEN_EXE="$<TARGET_FILE:flexkane-gen>" FLEXKANE_CMAKE_COMMAND="${CMAKE_COMMAND}")
  add_dependencies(test_kernel_cache flexkane flexkane-gen)
endif()
flexkane_test(test_checksum unit SOURCES unit/test_checksum.cpp LIBS flexkane_core)
flexkane_test(test_atomic_file unit SOURCES unit/test_atomic_file.cpp LIBS flexkane_core flexkane_files)
flexkane_test(test_interrupts integration SOURCES integration/test_interrupts.cpp LIBS flexkane_core)
target_compile_definitions(test_interrupts PRIVATE FLEXKANE_EXE="$<TARGET_FILE:flexkane>")
add_dependencies(test_interrupts flexkane)

# Linear models, eigen-analysis and Campbell diagrams (issue 26, docs/linear.md).
flexkane_test(test_linearize unit SOURCES unit/test_linearize.cpp LIBS flexkane_linear)
if(TARGET flexkane_fe)
  flexkane_test(test_fe_linear integration SOURCES integration/test_fe_linear.cpp LIBS flexkane_linear flexkane_fe)
endif()
flexkane_test(test_linear_cli integration SOURCES integration/test_linear_cli.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_linear_cli PRIVATE FLEXKANE_EXE="$<TARGET_FILE:flexkane>")
add_dependencies(test_linear_cli flexkane)
flexkane_test(test_linear_bad_input integration SOURCES integration/test_linear_bad_input.cpp)
target_compile_definitions(test_linear_bad_input PRIVATE FLEXKANE_EXE="$<TARGET_FILE:flexkane>")
add_dependencies(test_linear_bad_input flexkane)

# Tapered beams (issue 27, docs/tapered.md): the derivation with the properties inside the
# integrals against GiNaC's exact integrals, the runtime's quadrature of the tables, the FE.
if(FLEXKANE_WITH_GENERATOR)
  flexkane_test(test_tapered_derivation unit SOURCES unit/test_tapered_derivation.cpp LIBS flexkane_generator flexkane_abi)
  flexkane_test(test_tapered_integrals unit SOURCES unit/test_tapered_integrals.cpp LIBS flexkane_generator flexkane_runtime)
endif()
flexkane_test(test_tapered integration SOURCES integration/test_tapered.cpp LIBS flexkane_linear flexkane_runtime flexkane_fe)
# Tapered beams in the field models (issue 27): frequencies, M as the Hessian of T, the FE.
flexkane_test(test_field_taper integration SOURCES integration/test_field_taper.cpp LIBS flexkane_linear flexkane_runtime flexkane_fe)
