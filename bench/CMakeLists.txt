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

if(FLEXKANE_WITH_GENERATOR)
  add_executable(bench_generate bench_generate.cpp)
  target_link_libraries(bench_generate PRIVATE flexkane_generator flexkane_warnings)
  target_compile_definitions(bench_generate PRIVATE FLEXKANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                    FLEXKANE_CXX_COMPILER="${CMAKE_CXX_COMPILER}")
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fe/CMakeLists.txt)
  add_subdirectory(fe)
endif()
