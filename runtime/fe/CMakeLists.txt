# The nonlinear finite-element reference model (docs/spec.md "Nonlinear FE reference"): planar ANCF cable
# elements, generalized-alpha time integration with Newton on the consistent tangent.
add_library(flexkane_fe
  src/model.cpp
  src/applied_loads.cpp
  src/simulate.cpp
  src/statics.cpp
  src/driven_root.cpp
  src/root_support.cpp)
add_library(flexkane::fe ALIAS flexkane_fe)
target_include_directories(flexkane_fe PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flexkane_fe PUBLIC flexkane_core Eigen3::Eigen PRIVATE flexkane_warnings flexkane_sanitize)
target_compile_features(flexkane_fe PUBLIC cxx_std_20)
