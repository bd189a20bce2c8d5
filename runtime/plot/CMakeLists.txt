# Pictures of any run directory (`flexkane plot`, `simulate --plot`): charts, comparisons and the
# animation of the flight, drawn with gnuplot.
add_library(flexkane_plot STATIC src/run_data.cpp src/plots.cpp src/animation.cpp src/plot.cpp src/shape.cpp)
add_library(flexkane::plot ALIAS flexkane_plot)
target_include_directories(flexkane_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(flexkane_plot PUBLIC flexkane_runtime PRIVATE flexkane_warnings flexkane_front flexkane_sanitize)
