# The Python module `flexkane` (pybind11, numpy arrays): python/flexkane/__init__.py over the
# extension flexkane._flexkane. The build lays it out in build/python (PYTHONPATH=build/python);
# install puts it into the prefix's Python directory (FLEXKANE_INSTALL_PYTHONDIR).
# Debian's interpreter, the one python3-numpy and python3-pytest are installed for (a python3
# of pyenv or a virtualenv may come first on PATH); -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

# Relative to the prefix: Debian's lib/python3/dist-packages, else lib/python3.X/site-packages.
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
          "import sysconfig; s = 'deb_system' if 'deb_system' in sysconfig.get_scheme_names() else 'posix_prefix'; print(sysconfig.get_path('platlib', s, vars={'platbase': '', 'base': ''}).lstrip('/'))"
  OUTPUT_VARIABLE _fk_python_platlib OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
set(FLEXKANE_INSTALL_PYTHONDIR ${_fk_python_platlib} CACHE STRING
    "Where the Python package flexkane goes, relative to the prefix")

set(_fk_python_out ${CMAKE_BINARY_DIR}/python/flexkane)
# NO_EXTRAS: no LTO (a slow serial link for a thin wrapper) and no stripping.
pybind11_add_module(flexkane_python MODULE NO_EXTRAS src/module.cpp src/linear.cpp)
set_target_properties(flexkane_python PROPERTIES OUTPUT_NAME _flexkane LIBRARY_OUTPUT_DIRECTORY ${_fk_python_out})
target_link_libraries(flexkane_python PRIVATE flexkane_runtime flexkane_linear flexkane_warnings)
target_compile_definitions(flexkane_python PRIVATE FLEXKANE_VERSION="${PROJECT_VERSION}")
foreach(layer stability generator)
  if(TARGET flexkane_${layer})
    string(TOUPPER ${layer} LAYER)
    target_link_libraries(flexkane_python PRIVATE flexkane_${layer})
    target_compile_definitions(flexkane_python PRIVATE FLEXKANE_PYTHON_HAVE_${LAYER}=1)
  endif()
endforeach()
# Installed, the module finds libflexkane_* relative to itself; in a wheel (pip install ., setup.py)
# they lie beside it.
option(FLEXKANE_PYTHON_BUNDLE "Build the module for a wheel: its libraries beside it" OFF)
file(RELATIVE_PATH _fk_python_to_lib ${CMAKE_INSTALL_PREFIX}/${FLEXKANE_INSTALL_PYTHONDIR}/flexkane
     ${CMAKE_INSTALL_FULL_LIBDIR})
if(FLEXKANE_PYTHON_BUNDLE)
  set_target_properties(flexkane_python PROPERTIES INSTALL_RPATH "$ORIGIN")
else()
  set_target_properties(flexkane_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_fk_python_to_lib}")
endif()

# The pure-Python part, copied beside the extension at build time.
set(_fk_python_sources flexkane/__init__.py flexkane/linear.py)
set(_fk_python_copies "")
foreach(f IN LISTS _fk_python_sources)
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${CMAKE_BINARY_DIR}/python/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f} VERBATIM)
  list(APPEND _fk_python_copies ${CMAKE_BINARY_DIR}/python/${f})
endforeach()
add_custom_target(flexkane_python_sources ALL DEPENDS ${_fk_python_copies})
add_dependencies(flexkane_python flexkane_python_sources)

install(TARGETS flexkane_python LIBRARY DESTINATION ${FLEXKANE_INSTALL_PYTHONDIR}/flexkane)
install(FILES ${_fk_python_sources} DESTINATION ${FLEXKANE_INSTALL_PYTHONDIR}/flexkane)

# The interpreter the module is built for, for the tests (tests/install).
set(FLEXKANE_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "Python of the flexkane module")
