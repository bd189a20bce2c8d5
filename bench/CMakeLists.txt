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
