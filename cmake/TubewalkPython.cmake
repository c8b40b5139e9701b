# The Python module (issue 14, python/): Debian's python3-dev and pybind11-dev. It is built for
# the system interpreter /usr/bin/python3 (the one python3-numpy, python3-pytest and
# python3-matplotlib belong to) unless Python3_EXECUTABLE says otherwise; a python3 earlier on
# PATH (pyenv, conda) is not used by default (docs/decisions.md 64).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 QUIET COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
set(_tubewalk_python_default OFF)
if(Python3_FOUND AND pybind11_FOUND)
  set(_tubewalk_python_default ON)
endif()
option(TUBEWALK_BUILD_PYTHON "Build the Python module (ON when pybind11 and the Python 3 development files are found)"
       ${_tubewalk_python_default})
if(TUBEWALK_BUILD_PYTHON)
  if(NOT (Python3_FOUND AND pybind11_FOUND))
    message(FATAL_ERROR "TUBEWALK_BUILD_PYTHON needs python3-dev and pybind11-dev (scripts/install-deps.sh)")
  endif()
  # site-packages relative to the install prefix (the posix_prefix scheme: lib/python3.X/site-packages).
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '', 'base': ''}).lstrip('/'))"
    OUTPUT_VARIABLE _tubewalk_site OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0 OR _tubewalk_site STREQUAL "")
    set(_tubewalk_site lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
  endif()
  set(TUBEWALK_PYTHON_INSTALL_DIR "${_tubewalk_site}" CACHE STRING
      "Install directory of the Python package, relative to CMAKE_INSTALL_PREFIX")
  message(STATUS "tubewalk: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")
endif()
