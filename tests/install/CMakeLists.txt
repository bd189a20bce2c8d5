# The commands README.md and the docs show (issue 28).
if(FLEXKANE_PYTHON_EXECUTABLE)
  add_test(NAME doc_commands
    COMMAND ${FLEXKANE_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_doc_commands.py ${PROJECT_SOURCE_DIR}
            $<TARGET_FILE:flexkane>)
  set_tests_properties(doc_commands PROPERTIES LABELS integration)
endif()

# The library uses of issue 14: the Python module (pytest) and the installed package (the
# README's "Use it as a library" snippets against a temporary prefix, then the prefix moved).
if(TARGET flexkane_python)
  add_test(NAME python_module
    COMMAND ${FLEXKANE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python_module PROPERTIES LABELS integration
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${CMAKE_BINARY_DIR}/python;FLEXKANE_EXE=$<TARGET_FILE:flexkane>;FLEXKANE_SCENES=${PROJECT_SOURCE_DIR}/scenes")
  if(BUILD_SHARED_LIBS)
    add_test(NAME install_package
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${FLEXKANE_PYTHON_EXECUTABLE})
    set_tests_properties(install_package PROPERTIES LABELS integration)
  endif()
  # pip install . into a fresh virtual environment (pyproject.toml, setup.py): issue 28.
  add_test(NAME pip_install
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_pip_install.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/wheel
            ${FLEXKANE_PYTHON_EXECUTABLE})
  set_tests_properties(pip_install PROPERTIES LABELS integration TIMEOUT 3000)
endif()
