# The kernel ABI: the flat C contract between the generator, which writes kernel sets, and the
# runtime, which loads them. A header only; it depends on nothing, and nothing here depends on
# the runtime, so the generator includes nothing from runtime/.
add_library(flexkane_abi INTERFACE)
add_library(flexkane::abi ALIAS flexkane_abi)
target_include_directories(flexkane_abi INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
