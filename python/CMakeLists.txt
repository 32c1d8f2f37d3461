# The Python module `cadapt` (docs/python.md): pybind11 bindings over the library, as a package
# in the build tree's python/ folder (PYTHONPATH=build/python python3 -c "import cadapt").
set(_pkg ${PROJECT_BINARY_DIR}/python/cadapt)
pybind11_add_module(cadapt_python NO_EXTRAS src/module.cpp src/arrays.cpp src/models.cpp src/friction.cpp src/control.cpp
                    src/gains.cpp src/plants.cpp src/runs.cpp src/yaml_object.cpp src/ident.cpp src/excite.cpp
                    src/sweep.cpp)
set_target_properties(cadapt_python PROPERTIES OUTPUT_NAME _cadapt LIBRARY_OUTPUT_DIRECTORY ${_pkg})
target_include_directories(cadapt_python PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cadapt_python PRIVATE cadapt_experiment cadapt_urdf yaml-cpp fmt::fmt
                      cadapt_warnings)
target_compile_definitions(cadapt_python PRIVATE CADAPT_VERSION="${PROJECT_VERSION}")
# Only PyInit__cadapt leaves the extension: the static library's symbols (and yaml-cpp's, fmt's)
# bind inside it and cannot clash with another extension's.
target_link_options(cadapt_python PRIVATE -Wl,--exclude-libs,ALL)
# The pure-Python half of the package, copied next to the extension (re-copied when it changes).
foreach(_file __init__.py __main__.py _runs.py _ident.py _excite.py _table.py _sweep.py)
  configure_file(cadapt/${_file} ${_pkg}/${_file} COPYONLY)
endforeach()

# Where the prefix's Python finds packages: lib/python3.X/dist-packages on Debian (its
# posix_local scheme without the local/), lib/python3.X/site-packages elsewhere.
if(NOT DEFINED CADAPT_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python_EXECUTABLE} -c
      "import sysconfig as s; n = s.get_scheme_names(); sch = 'posix_local' if 'posix_local' in n else 'posix_prefix'; p = s.get_path('platlib', sch, vars={'platbase': '@P@', 'base': '@P@'}); print(p.replace('@P@/local/', '').replace('@P@/', ''))"
    OUTPUT_VARIABLE _pydir OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(CADAPT_PYTHON_INSTALL_DIR ${_pydir} CACHE STRING
      "Install folder of the Python package, relative to the prefix")
endif()
install(TARGETS cadapt_python LIBRARY DESTINATION ${CADAPT_PYTHON_INSTALL_DIR}/cadapt)
install(FILES cadapt/__init__.py cadapt/__main__.py cadapt/_runs.py cadapt/_ident.py
        cadapt/_excite.py cadapt/_table.py cadapt/_sweep.py
        DESTINATION ${CADAPT_PYTHON_INSTALL_DIR}/cadapt)
