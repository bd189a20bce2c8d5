# Kernel layer: the emitted sources of the shipped models, plus a registry of them.
# Needs only the ABI header and libm. With FLEXKANE_REGENERATE the sources are emitted into
# the build tree by flexkane-gen; otherwise they come from generated/ as committed.
set(_fk_sources "")
set(_fk_regenerate_commands "")
set(_fk_registry_decls "")
set(_fk_registry_rows "")
foreach(model IN LISTS FLEXKANE_SHIPPED_MODELS)
  string(REPLACE ":" ";" parts ${model})
  list(GET parts 0 variant)
  list(GET parts 1 stretch)
  list(GET parts 2 bending)
  # Optional fourth field: the load terms carried (T, TRa, TRn, Rn, ...); absent = all.
  list(LENGTH parts nparts)
  set(suffix "")
  set(loads_arg "")
  if(nparts GREATER 3)
    list(GET parts 3 loads)
    set(suffix "_${loads}")
    string(REGEX REPLACE "(T|Ra|Rn)" "\\1," loads_csv "${loads}")
    string(REGEX REPLACE ",$" "" loads_csv "${loads_csv}")
    set(loads_arg --loads ${loads_csv})
  endif()
  set(dir "${variant}_${stretch}x${bending}${suffix}")
  string(REPLACE "-" "_" cname "${variant}_${stretch}x${bending}${suffix}")
  set(file "fk_${cname}.cpp")
  if(FLEXKANE_REGENERATE)
    set(src "${CMAKE_BINARY_DIR}/generated/${dir}/${file}")
    add_custom_command(OUTPUT ${src}
      COMMAND flexkane-gen --variant ${variant} --stretch ${stretch} --bending ${bending} ${loads_arg}
              --out ${CMAKE_BINARY_DIR}/generated/${dir} --quiet
      DEPENDS flexkane-gen ${PROJECT_SOURCE_DIR}/templates/kernel.cpp.in
      COMMENT "Generating kernels ${dir}" VERBATIM)
  else()
    set(src "${PROJECT_SOURCE_DIR}/generated/${dir}/${file}")
  endif()
  list(APPEND _fk_sources ${src})
  list(APPEND _fk_regenerate_commands
       COMMAND flexkane-gen --variant ${variant} --stretch ${stretch} --bending ${bending} ${loads_arg}
               --out ${PROJECT_SOURCE_DIR}/generated/${dir} --quiet)
  string(APPEND _fk_registry_decls "const fk_model_info* fk_${cname}_info(void);\n")
  string(APPEND _fk_registry_rows "    fk_${cname}_info,\n")
endforeach()
configure_file(${CMAKE_CURRENT_LIST_DIR}/shipped_kernels.cpp.in ${CMAKE_BINARY_DIR}/shipped_kernels.cpp @ONLY)

add_library(flexkane_abi INTERFACE)
target_include_directories(flexkane_abi INTERFACE ${PROJECT_SOURCE_DIR}/runtime/include)

add_library(flexkane_kernels STATIC ${_fk_sources} ${CMAKE_BINARY_DIR}/shipped_kernels.cpp)
add_library(flexkane::kernels ALIAS flexkane_kernels)
target_link_libraries(flexkane_kernels PUBLIC flexkane_abi m PRIVATE flexkane_warnings flexkane_sanitize)
# Generated code is kept out of lint; it must still compile warning-clean.
set_source_files_properties(${_fk_sources} PROPERTIES SKIP_LINTING ON COMPILE_OPTIONS "-Werror")

# `cmake --build build --target regenerate-kernels` rewrites generated/ from the generator;
# the golden test then compares a fresh regeneration with what is committed.
if(FLEXKANE_WITH_GENERATOR)
  add_custom_target(regenerate-kernels ${_fk_regenerate_commands}
    DEPENDS flexkane-gen COMMENT "Regenerating generated/ for the shipped models" VERBATIM)
endif()
