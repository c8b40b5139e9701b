# The Python module `tubewalk` (issue 14, docs/python.md): a package directory holding
# __init__.py and the pybind11 extension _tubewalk, on the missions library the CLI uses.
# Build tree: ${PROJECT_BINARY_DIR}/python (PYTHONPATH=build/python); install:
# <prefix>/${TUBEWALK_PYTHON_INSTALL_DIR}/tubewalk.
set(_pkg ${PROJECT_BINARY_DIR}/python/tubewalk)
pybind11_add_module(tubewalk_python MODULE NO_EXTRAS
  src/module.cpp
  src/bind_problem_design.cpp
  src/bind_run.cpp)
set_target_properties(tubewalk_python PROPERTIES OUTPUT_NAME _tubewalk LIBRARY_OUTPUT_DIRECTORY ${_pkg})
target_compile_definitions(tubewalk_python PRIVATE TUBEWALK_VERSION="${PROJECT_VERSION}")
target_link_libraries(tubewalk_python PRIVATE tubewalk::missions tubewalk::design tubewalk::planning
                      tubewalk::runtime tubewalk::graph tubewalk::core tubewalk_warnings)
configure_file(tubewalk/__init__.py ${_pkg}/__init__.py COPYONLY)

# Installed next to the other libraries: RPATH from site-packages/tubewalk to <prefix>/lib.
file(RELATIVE_PATH _rel /${TUBEWALK_PYTHON_INSTALL_DIR}/tubewalk /${CMAKE_INSTALL_LIBDIR})
set_target_properties(tubewalk_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_rel}")
install(TARGETS tubewalk_python LIBRARY DESTINATION ${TUBEWALK_PYTHON_INSTALL_DIR}/tubewalk)
install(FILES tubewalk/__init__.py DESTINATION ${TUBEWALK_PYTHON_INSTALL_DIR}/tubewalk)
