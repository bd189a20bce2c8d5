cmake_minimum_required(VERSION 3.25)
project(flexkane VERSION 0.1.0 DESCRIPTION "Flexible beams in large overall motion: Kane's method, generated kernels"
        LANGUAGES C CXX)

option(FLEXKANE_WITH_GENERATOR "Build the GiNaC generator (flexkane generate, on-demand kernels, golden tests)" ON)
option(FLEXKANE_REGENERATE "Regenerate the shipped kernels at build time instead of using generated/" OFF)
option(FLEXKANE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FLEXKANE_BUILD_TESTS "Build the tests" ON)
option(FLEXKANE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(FLEXKANE_BUILD_PYTHON "Build the Python module flexkane (pybind11)" ON)
# Shared libraries make the installed package relocatable: the runtime finds its generator
# relative to its own file (runtime/src/install_layout.cpp). The install needs them.
option(BUILD_SHARED_LIBS "Build flexkane's libraries as shared libraries" ON)

# A unity build (8 files a translation unit) halves a clean build's CPU time: most of a file's
# time is parsing the same headers (Eigen, nlohmann-json, CLI11, GiNaC). docs/results.md has the
# measurement. -DCMAKE_UNITY_BUILD=OFF builds file by file (CI's sanitizer build does, so that each
# file stays self-contained).
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON CACHE BOOL "Build 8 sources a translation unit")
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8 CACHE STRING "Sources per unity translation unit")
endif()

# The static and object libraries (linear models, plots, work-precision, the paper's sections)
# compile beside the shared libraries they use instead of after them: on two cores the linear
# models' largest unit no longer runs alone (docs/results.md, "How long the main job takes").
set(CMAKE_OPTIMIZE_DEPENDENCIES ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
# Installed programs and libraries find flexkane's libraries relative to themselves, so the
# prefix can be moved; the build tree keeps CMake's absolute build RPATH.
file(RELATIVE_PATH FLEXKANE_BINDIR_TO_LIBDIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
file(RELATIVE_PATH FLEXKANE_LIBDIR_TO_BINDIR ${CMAKE_INSTALL_FULL_LIBDIR} ${CMAKE_INSTALL_FULL_BINDIR})
set(CMAKE_INSTALL_RPATH "$ORIGIN" "$ORIGIN/${FLEXKANE_BINDIR_TO_LIBDIR}")

# Warnings and sanitizers travel as an interface target, not as global state.
add_library(flexkane_warnings INTERFACE)
target_compile_options(flexkane_warnings INTERFACE -Wall -Wextra)
# GCC 12 warns -Wrestrict on plain std::string concatenation (a false positive, GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(flexkane_warnings INTERFACE -Wno-restrict)
endif()
# The layers no run spends its time in (the command line, the paper's sections, the plots, the
# sweeps' and maps' bookkeeping, the model identity, and the generator, whose derivations take
# well under a second a set beside the seconds of their compile): -O1 in a Release build, which
# compiles their largest units about a third faster than -O3 (docs/results.md, "How long the main
# job takes"). The runtime, the FE, the linear models and the kernels keep -O3.
add_library(flexkane_front INTERFACE)
target_compile_options(flexkane_front INTERFACE $<$<CONFIG:Release>:-O1>)
add_library(flexkane_sanitize INTERFACE)
if(FLEXKANE_SANITIZE)
  target_compile_options(flexkane_sanitize INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                     -fno-sanitize-recover=undefined)
  target_link_options(flexkane_sanitize INTERFACE -fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GSL 2.5 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
if(FLEXKANE_WITH_GENERATOR)
  pkg_check_modules(GINAC REQUIRED IMPORTED_TARGET ginac>=1.7)
  pkg_check_modules(CLN REQUIRED IMPORTED_TARGET cln>=1.3)
endif()
if(FLEXKANE_REGENERATE AND NOT FLEXKANE_WITH_GENERATOR)
  message(FATAL_ERROR "FLEXKANE_REGENERATE needs FLEXKANE_WITH_GENERATOR")
endif()

# The mode sets shipped in generated/ (variant:stretch:bending[:loads]), linked into the
# runtime. Without a load field a set carries every load term; the paper's scenes get sets
# with only the terms they use (T: torque; TRn: torque and a force fixed in N).
set(FLEXKANE_SHIPPED_MODELS
    present:2:3 present-sym:2:3 classical:2:3
    present:3:5 present-sym:3:5 classical:3:5
    present:0:1 present:1:2 present:2:5
    present:2:3:T present:2:3:TRn classical:2:3:T present-sym:2:3:T present-sym:2:3:TRn
    consistent:0:1 consistent:2:3 consistent:3:5 consistent:2:3:T consistent:2:3:TRn
    nonlinear:0:1 nonlinear:2:3 nonlinear:3:5 nonlinear:2:3:T nonlinear:2:3:TRn)

add_subdirectory(abi)
add_subdirectory(files)
add_subdirectory(model_id)
if(FLEXKANE_WITH_GENERATOR)
  add_subdirectory(generator)
endif()
include(cmake/FlexkaneKernels.cmake)
add_subdirectory(runtime)

# What scripts/paper.sh builds, as one target: the Makefiles build targets named on one command
# line one after the other, so `--target flexkane flexkane-gen` left flexkane-gen's last unit alone.
add_custom_target(main-job)
add_dependencies(main-job flexkane)
if(TARGET flexkane-gen)
  add_dependencies(main-job flexkane-gen)
endif()

if(FLEXKANE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
# cmake --install: programs, headers, libraries, shipped kernels, CMake package, pkg-config.
include(cmake/FlexkaneInstall.cmake)

if(FLEXKANE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLEXKANE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
