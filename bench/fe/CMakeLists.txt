# Convergence and cost of the FE reference (docs/fe.md): a plain program that prints Markdown tables.
add_executable(fe_convergence fe_convergence.cpp)
target_link_libraries(fe_convergence PRIVATE flexkane_fe flexkane_warnings)
target_compile_definitions(fe_convergence PRIVATE FLEXKANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
