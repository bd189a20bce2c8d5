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

# The generator's source hash (cmake/GeneratorSourceHash.cmake), recomputed at build time when
# any of these files changes; the directories are globbed (not recursively) so that a new file
# in them is hashed too.
file(GLOB FLEXKANE_GENERATOR_HASHED CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/generator/src/* ${PROJECT_SOURCE_DIR}/generator/include/flexkane/generator/*
     ${PROJECT_SOURCE_DIR}/generator/*.in ${PROJECT_SOURCE_DIR}/templates/*
     ${PROJECT_SOURCE_DIR}/model_id/src/* ${PROJECT_SOURCE_DIR}/model_id/include/flexkane/*)
list(APPEND FLEXKANE_GENERATOR_HASHED ${PROJECT_SOURCE_DIR}/abi/include/flexkane/kernel_abi.h)
list(SORT FLEXKANE_GENERATOR_HASHED)
string(REPLACE ";" "\n" _fk_hashed_lines "${FLEXKANE_GENERATOR_HASHED}")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/hashed_sources.txt CONTENT "${_fk_hashed_lines}\n")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/source_hash.cpp
  COMMAND ${CMAKE_COMMAND} -DLIST=${CMAKE_CURRENT_BINARY_DIR}/hashed_sources.txt -DROOT=${PROJECT_SOURCE_DIR}
          "-DTOOLS=GiNaC ${GINAC_VERSION} CLN ${CLN_VERSION}" -DOUT=${CMAKE_CURRENT_BINARY_DIR}/source_hash.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/GeneratorSourceHash.cmake
  DEPENDS ${FLEXKANE_GENERATOR_HASHED} ${CMAKE_CURRENT_BINARY_DIR}/hashed_sources.txt
          ${PROJECT_SOURCE_DIR}/cmake/GeneratorSourceHash.cmake
  COMMENT "Hashing the generator's sources"
  VERBATIM)

add_library(flexkane_generator
  src/generate.cpp
  src/derivation.cpp
  src/field_model.cpp
  src/field_jacobian.cpp
  src/field_emit.cpp
  src/field_modal.cpp
  src/codegen.cpp
  src/emit.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/templates_embedded.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/field_template_embedded.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/source_hash.cpp
  src/version.cpp)
add_library(flexkane::generator ALIAS flexkane_generator)
target_include_directories(flexkane_generator PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flexkane_generator PUBLIC flexkane_model_id PkgConfig::GINAC PkgConfig::CLN PRIVATE flexkane_abi flexkane_files flexkane_warnings
                      flexkane_front)
target_compile_features(flexkane_generator PUBLIC cxx_std_20)
set_property(SOURCE src/version.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             "FLEXKANE_GENERATOR_TOOLS=\"GiNaC ${GINAC_VERSION} CLN ${CLN_VERSION}\"")

add_executable(flexkane-gen src/main.cpp)
target_link_libraries(flexkane-gen PRIVATE flexkane_generator CLI11::CLI11 flexkane_warnings flexkane_front flexkane_sanitize)
