# The hand-written Eigen implementation of Seo & Yoo's Eqs. (27)-(31) for 2 stretch + 3
# bending modes: an independent check of the generated kernels and the baseline of the kernel
# benchmark. It depends on Eigen only (no generator, no generated code).
add_library(flexkane_handwritten STATIC handwritten_2x3.cpp handwritten_2x3.hpp)
add_library(flexkane::handwritten ALIAS flexkane_handwritten)
target_include_directories(flexkane_handwritten PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flexkane_handwritten PUBLIC Eigen3::Eigen PRIVATE flexkane_warnings flexkane_sanitize)
target_compile_features(flexkane_handwritten PUBLIC cxx_std_20)

flexkane_test(test_handwritten unit SOURCES test_handwritten.cpp LIBS flexkane_handwritten flexkane_runtime)
