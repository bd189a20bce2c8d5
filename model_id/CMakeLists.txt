# Model identity: names, canonical text and hash of a kernel set. No GiNaC, no runtime: the
# generator, the kernel registry and the build (tools/model_names) share it.
add_library(flexkane_model_id src/model_id.cpp)
add_library(flexkane::model_id ALIAS flexkane_model_id)
target_include_directories(flexkane_model_id PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flexkane_model_id PRIVATE flexkane_warnings flexkane_front flexkane_sanitize)
target_compile_features(flexkane_model_id PUBLIC cxx_std_20)
