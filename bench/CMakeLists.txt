# Benchmarks (figures go in the README and closing notes; never timing assertions in tests).
find_package(benchmark CONFIG REQUIRED)

add_executable(bench_kernels bench_kernels.cpp)
target_link_libraries(bench_kernels PRIVATE flexkane_runtime benchmark::benchmark flexkane_warnings)
target_compile_definitions(bench_kernels PRIVATE FLEXKANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET flexkane_handwritten)
  target_link_libraries(bench_kernels PRIVATE flexkane_handwritten)
  target_compile_definitions(bench_kernels PRIVATE FLEXKANE_HAVE_HANDWRITTEN=1)
endif()
if(TARGET flexkane_generic_modal)
  target_link_libraries(bench_kernels PRIVATE flexkane_generic_modal)
  target_compile_definitions(bench_kernels PRIVATE FLEXKANE_HAVE_GENERIC=1)
endif()
if(TARGET flexkane-gen)
  # The sweep's on-demand sets (present 4x8, 6x10, 10x20) are made with the build's generator.
  target_compile_definitions(bench_kernels PRIVATE FLEXKANE_GEN_EXE="$<TARGET_FILE:flexkane-gen>")
  add_dependencies(bench_kernels flexkane-gen)
endif()

# The combined kernels against the single kernels they replace (issue 15, docs/kernel_bench.md).
add_executable(bench_combined bench_combined.cpp)
target_link_libraries(bench_combined PRIVATE flexkane_runtime benchmark::benchmark flexkane_warnings)
target_compile_definitions(bench_combined PRIVATE FLEXKANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET flexkane-gen)
  target_compile_definitions(bench_combined PRIVATE FLEXKANE_GEN_EXE="$<TARGET_FILE:flexkane-gen>")
  add_dependencies(bench_combined flexkane-gen)
endif()

# The field models' right-hand side beside present's, 0x1 to 10x20 (docs/field_models.md).
add_executable(bench_field_kernels bench_field_kernels.cpp)
target_link_libraries(bench_field_kernels PRIVATE flexkane_runtime benchmark::benchmark flexkane_warnings)
target_compile_definitions(bench_field_kernels PRIVATE FLEXKANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET flexkane-gen)
  target_compile_definitions(bench_field_kernels PRIVATE FLEXKANE_GEN_EXE="$<TARGET_FILE:flexkane-gen>")
  add_dependencies(bench_field_kernels flexkane-gen)
endif()

if(FLEXKANE_WITH_GENERATOR)
  add_executable(bench_generate bench_generate.cpp)
  target_link_libraries(bench_generate PRIVATE flexkane_generator flexkane_warnings)
  target_compile_definitions(bench_generate PRIVATE FLEXKANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                    FLEXKANE_CXX_COMPILER="${CMAKE_CXX_COMPILER}")
  # The consistent model's quadrature kernels against its modal form (issue 11, docs/field_models.md).
  add_executable(bench_modal_form bench_modal_form.cpp)
  target_link_libraries(bench_modal_form PRIVATE flexkane_generator flexkane_runtime benchmark::benchmark flexkane_warnings)
  target_compile_definitions(bench_modal_form PRIVATE FLEXKANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                      FLEXKANE_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                                      FLEXKANE_GEN_EXE="$<TARGET_FILE:flexkane-gen>")
  add_dependencies(bench_modal_form flexkane-gen)
  # The present kernels' straight-line printing against the loop form (issue 12, docs/kernel_bench.md).
  add_executable(bench_loop_form bench_loop_form.cpp)
  target_link_libraries(bench_loop_form PRIVATE flexkane_generator flexkane_runtime benchmark::benchmark flexkane_warnings)
  target_compile_definitions(bench_loop_form PRIVATE FLEXKANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                     FLEXKANE_BINARY_DIR="${PROJECT_BINARY_DIR}")
endif()

# Prescribed motion (docs/prescribed_motion.md): the runtime's partition of the free model's
# kernels against kernels derived with the motion substituted (prescribed_reduced_gen), present
# 2x3, 3x5 (shipped) and 6x10 (made here by flexkane-gen, with the same flags as the bench).
if(TARGET flexkane_generator AND TARGET flexkane-gen)
  add_executable(prescribed_reduced_gen prescribed_reduced_gen.cpp)
  target_link_libraries(prescribed_reduced_gen PRIVATE flexkane_generator flexkane_warnings)
  set(_fk_prescribed_dir ${CMAKE_CURRENT_BINARY_DIR}/prescribed)
  set(_fk_prescribed_sources)
  foreach(_fk_set "2;3;all;present_2x3" "3;5;all;present_3x5" "6;10;none;present_6x10_free")
    list(GET _fk_set 0 _fk_s)
    list(GET _fk_set 1 _fk_b)
    list(GET _fk_set 2 _fk_loads)
    list(GET _fk_set 3 _fk_name)
    add_custom_command(
      OUTPUT ${_fk_prescribed_dir}/reduced_${_fk_name}.cpp
      COMMAND ${CMAKE_COMMAND} -E make_directory ${_fk_prescribed_dir}
      COMMAND prescribed_reduced_gen present ${_fk_s} ${_fk_b} ${_fk_loads} ${_fk_prescribed_dir}/reduced_${_fk_name}.cpp
      DEPENDS prescribed_reduced_gen
      COMMENT "Deriving the prescribed-motion reduction of present ${_fk_s}x${_fk_b}"
      VERBATIM)
    list(APPEND _fk_prescribed_sources ${_fk_prescribed_dir}/reduced_${_fk_name}.cpp)
  endforeach()
  set_source_files_properties(${_fk_prescribed_sources} PROPERTIES HEADER_FILE_ONLY ON)
  add_custom_command(
    OUTPUT ${_fk_prescribed_dir}/fk_present_6x10_free.cpp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_fk_prescribed_dir}
    COMMAND flexkane-gen --variant present --stretch 6 --bending 10 --loads none --out ${_fk_prescribed_dir} --quiet
    DEPENDS flexkane-gen
    COMMENT "Generating present 6x10 for bench_prescribed"
    VERBATIM)
  add_executable(bench_prescribed bench_prescribed.cpp ${_fk_prescribed_dir}/fk_present_6x10_free.cpp
                                  ${_fk_prescribed_sources})
  target_include_directories(bench_prescribed PRIVATE ${_fk_prescribed_dir})
  target_link_libraries(bench_prescribed PRIVATE flexkane_runtime benchmark::benchmark flexkane_warnings)
  target_compile_definitions(bench_prescribed PRIVATE FLEXKANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(FLEXKANE_BUILD_TESTS)
    # Not a timing assertion: the binary exits 1 when the reduced kernels and the partition differ.
    add_test(NAME bench_prescribed_smoke COMMAND bench_prescribed --benchmark_min_time=0.001)
    set_tests_properties(bench_prescribed_smoke PROPERTIES LABELS integration)
  endif()
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fe/CMakeLists.txt)
  add_subdirectory(fe)
endif()

# A smoke test of the kernel sweep (not a timing assertion): the benchmark binary runs the size
# sweep over the shipped present sets, and the script fits a growth exponent for each path.
if(FLEXKANE_BUILD_TESTS)
  add_test(NAME bench_kernel_sweep_smoke
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kernel_sweep.sh ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/kernel-sweep-smoke --benchmark_filter=^rhs/present_
                   --benchmark_min_time=0.001)
  # Five shipped present sets (0x1, 1x2, 2x3, 2x5, 3x5) on each of the four paths.
  set_tests_properties(bench_kernel_sweep_smoke PROPERTIES
    LABELS integration
    ENVIRONMENT FLEXKANE_BENCH_ON_DEMAND=0
    PASS_REGULAR_EXPRESSION "generated:structured[ ,]+5[ ,].*generic:lu[ ,]+5[ ,]")
endif()

# The paper report's spin-up plane alone, full resolution (docs/prescribed_motion.md).
if(TARGET flexkane_stability)
  add_executable(spinup_plane_run spinup_plane_run.cpp)
  target_link_libraries(spinup_plane_run PRIVATE flexkane_stability flexkane_warnings)
  target_compile_definitions(spinup_plane_run PRIVATE FLEXKANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Whole runs as the work-precision sweep times them: set-up and per-sample cost of cheap runs
# (issue 25 item 4, docs/kernel_bench.md "Whole-run overhead").
add_executable(bench_run_overhead bench_run_overhead.cpp)
target_link_libraries(bench_run_overhead PRIVATE flexkane_runtime benchmark::benchmark flexkane_warnings)
target_compile_definitions(bench_run_overhead PRIVATE FLEXKANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
