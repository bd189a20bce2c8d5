# The hand-written Eigen implementation of Seo & Yoo's Eqs. (27)-(31) for 2 stretch + 3
# bending modes: an independent check of the generated kernels and the baseline of the kernel
# benchmark. It depends on Eigen only (no generator, no generated code).
add_library(flexkane_handwritten STATIC handwritten_2x3.cpp handwritten_2x3.hpp)
add_library(flexkane::handwritten ALIAS flexkane_handwritten)
target_include_directories(flexkane_handwritten PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flexkane_handwritten PUBLIC Eigen3::Eigen PRIVATE flexkane_warnings flexkane_sanitize)
target_compile_features(flexkane_handwritten PUBLIC cxx_std_20)

flexkane_test(test_handwritten unit SOURCES test_handwritten.cpp LIBS flexkane_handwritten flexkane_runtime)

# The same equations for any mode counts, with the modal integrals as dynamic Eigen matrices
# (evaluated with the runtime's quadrature): a check of every generated set and the generic
# baseline of the kernel benchmark.
add_library(flexkane_generic_modal STATIC generic_modal.cpp generic_modal.hpp)
add_library(flexkane::generic_modal ALIAS flexkane_generic_modal)
target_include_directories(flexkane_generic_modal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flexkane_generic_modal PUBLIC Eigen3::Eigen flexkane_runtime PRIVATE flexkane_warnings flexkane_sanitize)
target_compile_features(flexkane_generic_modal PUBLIC cxx_std_20)

# The test compiles generic_modal.cpp itself, with Eigen's no-malloc guard and assertions on,
# so that it can check that a call allocates nothing.
flexkane_test(test_generic_modal unit SOURCES test_generic_modal.cpp generic_modal.cpp LIBS flexkane_runtime)
target_include_directories(test_generic_modal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_generic_modal PRIVATE EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(test_generic_modal PRIVATE -UNDEBUG)
if(TARGET flexkane-gen)
  # One set made on demand (present 4x8) with the build's generator.
  target_compile_definitions(test_generic_modal PRIVATE FLEXKANE_GEN_EXE="$<TARGET_FILE:flexkane-gen>")
  add_dependencies(test_generic_modal flexkane-gen)
endif()
