# The Python module (python/, docs/python.md) under pytest, one ctest entry per test file (label
# python). pytest's own exit codes fail the test, including 5 (no tests collected).
if(NOT TARGET tubewalk_python)
  return()
endif()
set(_files test_problem_design.py test_plan_simulate.py test_missions.py test_install.py test_examples.py)
foreach(f ${_files})
  get_filename_component(name ${f} NAME_WE)
  add_test(NAME python.${name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${f}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.${name} PROPERTIES LABELS "python;quick" TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg;TUBEWALK_CLI=$<TARGET_FILE:tubewalk_cli>;TUBEWALK_SOURCE_DIR=${PROJECT_SOURCE_DIR};TUBEWALK_BUILD_DIR=${PROJECT_BINARY_DIR};TUBEWALK_PYTHON=${Python3_EXECUTABLE};TUBEWALK_PYTHON_INSTALL_DIR=${TUBEWALK_PYTHON_INSTALL_DIR};TUBEWALK_CMAKE=${CMAKE_COMMAND}")
endforeach()
