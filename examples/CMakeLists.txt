# flexkane's examples, built against an installed flexkane:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-examples
cmake_minimum_required(VERSION 3.25)
project(flexkane_examples LANGUAGES CXX)

find_package(flexkane 0.1 CONFIG REQUIRED COMPONENTS runtime)  # no GiNaC needed

# A program on the runtime API: load a scene, run it, print the tip history.
add_executable(simulate_scene simulate_scene/main.cpp)
target_link_libraries(simulate_scene PRIVATE flexkane::runtime)

# A program that compiles a generated kernel set itself and integrates it with its own loop:
# it needs only the ABI header and the set's source (no flexkane library).
add_executable(own_loop own_loop/own_loop.cpp)
target_link_libraries(own_loop PRIVATE flexkane::abi)
target_include_directories(own_loop PRIVATE ${flexkane_KERNEL_SOURCE_DIR}/present_2x3_T)
target_compile_features(own_loop PRIVATE cxx_std_17)
