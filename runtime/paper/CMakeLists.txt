# The paper reproduction (`flexkane paper`): the document model, the shared runs and figure
# writers, and one file per report section under sections/ (each registers itself; see
# src/paper.cpp for how to add a section or a figure). An object library, so that every
# section's registration is linked into the executable.
file(GLOB FLEXKANE_PAPER_SECTIONS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sections/*.cpp)
add_library(flexkane_paper OBJECT
  src/document.cpp
  src/paper.cpp
  src/paper_context.cpp
  src/common_figures.cpp
  ${FLEXKANE_PAPER_SECTIONS})
target_include_directories(flexkane_paper PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(flexkane_paper PUBLIC flexkane_runtime flexkane_linear PRIVATE flexkane_warnings flexkane_front flexkane_sanitize)
if(TARGET flexkane_work_precision)
  target_link_libraries(flexkane_paper PUBLIC flexkane_work_precision)
  target_compile_definitions(flexkane_paper PRIVATE FLEXKANE_HAVE_WORK_PRECISION=1)
endif()
if(TARGET flexkane_stability)
  target_link_libraries(flexkane_paper PUBLIC flexkane_stability)
  target_compile_definitions(flexkane_paper PRIVATE FLEXKANE_HAVE_STABILITY=1)
endif()
