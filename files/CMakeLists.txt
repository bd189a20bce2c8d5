# Files written whole or not at all (write, fsync, rename, fsync of the directory): one header,
# shared by the generator (emitted kernel sets) and the runtime (results, reports, the kernel
# cache), so that neither reaches into the other. It depends on nothing but POSIX.
add_library(flexkane_files INTERFACE)
add_library(flexkane::files ALIAS flexkane_files)
target_include_directories(flexkane_files INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
