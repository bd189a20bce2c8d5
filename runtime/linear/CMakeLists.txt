# Linear models of a scene (issue 26, docs/linear.md): state-space matrices about an operating
# point, eigen-analysis (modal methods and the FE about the same spinning beam), Campbell
# diagrams. After the runtime and the FE; used by the command line, the paper and Python.
# Static, as the other study layers (plot, work_precision): linked into the programs and the
# Python module, nothing to install; position independent for the module.
add_library(flexkane_linear STATIC
  src/linearize.cpp
  src/steady.cpp
  src/eigen.cpp
  src/fe_modes.cpp
  src/fe_linear.cpp
  src/fe_point.cpp
  src/fe_model.cpp
  src/campbell.cpp
  src/linear_output.cpp
  src/npz.cpp)
add_library(flexkane::linear ALIAS flexkane_linear)
target_include_directories(flexkane_linear PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(flexkane_linear PUBLIC flexkane_runtime PRIVATE flexkane_warnings flexkane_sanitize)
if(TARGET flexkane_fe)
  target_link_libraries(flexkane_linear PRIVATE flexkane_fe)
  target_compile_definitions(flexkane_linear PRIVATE FLEXKANE_HAVE_FE=1)
endif()
target_compile_features(flexkane_linear PUBLIC cxx_std_20)
set_target_properties(flexkane_linear PROPERTIES POSITION_INDEPENDENT_CODE ON)
