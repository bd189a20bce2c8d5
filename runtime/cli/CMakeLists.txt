# The command line's edge, shared with flexkane-gen: the flag checks and their messages
# (flags.cpp) and the one mapping of exceptions to exit statuses (exit_status.cpp, which knows
# the generator's errors when the generator is built).
add_library(flexkane_cli_edge STATIC exit_status.cpp flags.cpp)
target_include_directories(flexkane_cli_edge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flexkane_cli_edge PUBLIC flexkane_core CLI11::CLI11 PRIVATE flexkane_warnings flexkane_front flexkane_sanitize)
if(FLEXKANE_WITH_GENERATOR)
  target_include_directories(flexkane_cli_edge PRIVATE ${PROJECT_SOURCE_DIR}/generator/include)
  target_compile_definitions(flexkane_cli_edge PRIVATE FLEXKANE_HAVE_GENERATOR=1)
  target_link_libraries(flexkane-gen PRIVATE flexkane_cli_edge)
endif()

# Command line: the top layer; it may link the generator (flexkane generate) and the FE.
add_executable(flexkane main.cpp cmd_simulate.cpp cmd_generate.cpp cmd_paper.cpp cmd_stability.cpp cmd_bench.cpp cmd_plot.cpp cmd_linearize.cpp cmd_campbell.cpp)
target_link_libraries(flexkane PRIVATE flexkane_cli_edge flexkane_runtime flexkane_linear flexkane_paper flexkane_plot CLI11::CLI11 flexkane_warnings flexkane_front flexkane_sanitize)
if(FLEXKANE_WITH_GENERATOR)
  target_link_libraries(flexkane PRIVATE flexkane_generator)
  target_compile_definitions(flexkane PRIVATE FLEXKANE_HAVE_GENERATOR=1)
endif()
if(TARGET flexkane_work_precision)
  target_link_libraries(flexkane PRIVATE flexkane_work_precision)
  target_compile_definitions(flexkane PRIVATE FLEXKANE_HAVE_WORK_PRECISION=1)
endif()
if(TARGET flexkane_stability)
  target_link_libraries(flexkane PRIVATE flexkane_stability)
  target_compile_definitions(flexkane PRIVATE FLEXKANE_HAVE_STABILITY=1)
endif()
