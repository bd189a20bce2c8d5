# Generator layer: links GiNaC and CLN; nothing below it depends on them.
set(FLEXKANE_TEMPLATE ${PROJECT_SOURCE_DIR}/templates/kernel.cpp.in)
file(READ ${FLEXKANE_TEMPLATE} FLEXKANE_TEMPLATE_TEXT)
configure_file(templates_embedded.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/templates_embedded.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FLEXKANE_TEMPLATE})
# The field models' template (consistent, nonlinear: quadrature kernels).
set(FLEXKANE_FIELD_TEMPLATE ${PROJECT_SOURCE_DIR}/templates/field_kernel.cpp.in)
file(READ ${FLEXKANE_FIELD_TEMPLATE} FLEXKANE_FIELD_TEMPLATE_TEXT)
configure_file(field_template_embedded.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/field_template_embedded.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FLEXKANE_FIELD_TEMPLATE})

add_library(flexkane_generator
  src/model.cpp
  src/derivation.cpp
  src/field_model.cpp
  src/field_emit.cpp
  src/codegen.cpp
  src/emit.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/templates_embedded.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/field_template_embedded.cpp)
add_library(flexkane::generator ALIAS flexkane_generator)
target_include_directories(flexkane_generator PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flexkane_generator PUBLIC flexkane_model_id PkgConfig::GINAC PkgConfig::CLN PRIVATE flexkane_abi flexkane_warnings)
target_compile_features(flexkane_generator PUBLIC cxx_std_20)

add_executable(flexkane-gen src/main.cpp)
target_link_libraries(flexkane-gen PRIVATE flexkane_generator CLI11::CLI11 flexkane_warnings flexkane_sanitize)
