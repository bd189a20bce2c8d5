# Kernel layer: the emitted sources of the shipped models, plus a registry of them.
# Needs only the ABI header and libm. With FLEXKANE_REGENERATE the sources are emitted into
# the build tree by flexkane-gen; otherwise they come from generated/ as committed.
# The names of the shipped sets come from the model identity itself (model_id/): a tiny tool
# built from it at configure time prints them, so that CMake never re-derives a name.
try_run(_fk_names_run _fk_names_compiled
  SOURCES ${PROJECT_SOURCE_DIR}/model_id/tools/model_names.cpp ${PROJECT_SOURCE_DIR}/model_id/src/model_id.cpp
  CMAKE_FLAGS "-DINCLUDE_DIRECTORIES=${PROJECT_SOURCE_DIR}/model_id/include"
  CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON
  COMPILE_OUTPUT_VARIABLE _fk_names_compile_log
  RUN_OUTPUT_STDOUT_VARIABLE _fk_names_cmake
  RUN_OUTPUT_STDERR_VARIABLE _fk_names_error
  ARGS ${FLEXKANE_SHIPPED_MODELS})
if(NOT _fk_names_compiled)
  message(FATAL_ERROR "cannot build model_id/tools/model_names:\n${_fk_names_compile_log}")
endif()
if(NOT _fk_names_run EQUAL 0)
  message(FATAL_ERROR "FLEXKANE_SHIPPED_MODELS: ${_fk_names_error}")
endif()
set(FLEXKANE_SHIPPED_DIRS "")
file(WRITE ${CMAKE_BINARY_DIR}/shipped_model_names.cmake "${_fk_names_cmake}")
include(${CMAKE_BINARY_DIR}/shipped_model_names.cmake)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/model_id/tools/model_names.cpp ${PROJECT_SOURCE_DIR}/model_id/src/model_id.cpp
  ${PROJECT_SOURCE_DIR}/model_id/include/flexkane/model_id.hpp)

set(_fk_sources "")
set(_fk_regenerate_commands "")
set(_fk_registry_decls "")
set(_fk_registry_rows "")
foreach(dir IN LISTS FLEXKANE_SHIPPED_DIRS)
  set(prefix ${FLEXKANE_SHIPPED_${dir}_PREFIX})
  set(file ${FLEXKANE_SHIPPED_${dir}_FILE})
  set(args ${FLEXKANE_SHIPPED_${dir}_ARGS})
  if(FLEXKANE_REGENERATE)
    set(src "${CMAKE_BINARY_DIR}/generated/${dir}/${file}")
    add_custom_command(OUTPUT ${src}
      COMMAND flexkane-gen ${args} --out ${CMAKE_BINARY_DIR}/generated/${dir} --quiet
      DEPENDS flexkane-gen ${PROJECT_SOURCE_DIR}/templates/kernel.cpp.in
      COMMENT "Generating kernels ${dir}" VERBATIM)
  else()
    set(src "${PROJECT_SOURCE_DIR}/generated/${dir}/${file}")
  endif()
  list(APPEND _fk_sources ${src})
  list(APPEND _fk_regenerate_commands
       COMMAND flexkane-gen ${args} --out ${PROJECT_SOURCE_DIR}/generated/${dir} --quiet)
  string(APPEND _fk_registry_decls "const fk_model_info* fk_${prefix}_info(void);\n")
  string(APPEND _fk_registry_rows "    fk_${prefix}_info,\n")
endforeach()
configure_file(${CMAKE_CURRENT_LIST_DIR}/shipped_kernels.cpp.in ${CMAKE_BINARY_DIR}/shipped_kernels.cpp @ONLY)

add_library(flexkane_kernels ${_fk_sources} ${CMAKE_BINARY_DIR}/shipped_kernels.cpp)
add_library(flexkane::kernels ALIAS flexkane_kernels)
target_link_libraries(flexkane_kernels PUBLIC flexkane_abi m PRIVATE flexkane_warnings flexkane_sanitize)
# Generated code is kept out of lint; it must still compile warning-clean. Each set is compiled
# alone even in a unity build (the main job's), as the kernel cache compiles it.
set_target_properties(flexkane_kernels PROPERTIES UNITY_BUILD OFF)
set_source_files_properties(${_fk_sources} PROPERTIES SKIP_LINTING ON COMPILE_OPTIONS "-Werror")

# `cmake --build build --target regenerate-kernels` rewrites generated/ from the generator;
# the golden test then compares a fresh regeneration with what is committed.
if(FLEXKANE_WITH_GENERATOR)
  add_custom_target(regenerate-kernels ${_fk_regenerate_commands}
    DEPENDS flexkane-gen COMMENT "Regenerating generated/ for the shipped models" VERBATIM)
endif()
