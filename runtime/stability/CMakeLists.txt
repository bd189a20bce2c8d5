# Stability sweeps (paper Figs. 11-13, issue 6): the library behind `flexkane stability`, which the
# paper reproduction calls too. See docs/stability.md.
find_package(Threads REQUIRED)
add_library(flexkane_stability
  src/spec.cpp
  src/sweep.cpp
  src/output.cpp
  src/spinup_plane.cpp)
add_library(flexkane::stability ALIAS flexkane_stability)
target_include_directories(flexkane_stability PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flexkane_stability PUBLIC flexkane_runtime Threads::Threads
                      PRIVATE flexkane_warnings flexkane_front flexkane_sanitize)
target_compile_features(flexkane_stability PUBLIC cxx_std_20)
