# The Python module's tests (pytest, with the interpreter the module was built for): one ctest
# per file, the module from the build tree, the command line for the oracles.
foreach(name model control simulate plants errors examples identify excite inputs adaptation
             real_log sweep)
  add_test(NAME python_${name}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(python_${name} PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;CADAPT_CLI=$<TARGET_FILE:cadapt_cli>;CADAPT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()
