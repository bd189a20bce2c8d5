# Work against precision (issue 7): a sweep of every method's runs against a converged FE
# solution; used by `flexkane bench accuracy` and by the paper report.
add_library(flexkane_work_precision STATIC src/work_precision.cpp)
add_library(flexkane::work_precision ALIAS flexkane_work_precision)
target_include_directories(flexkane_work_precision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(flexkane_work_precision PUBLIC flexkane_runtime
                      PRIVATE flexkane_warnings flexkane_front flexkane_sanitize)
