# GEOTRACE_PYTHON: build the Python module `geotrace` (python/). Its default is ON where the
# interpreter's development files, its numpy and pybind11 are all found, OFF otherwise; asked for
# ON explicitly, a missing piece is an error.
#
# The interpreter is Debian's /usr/bin/python3 unless Python3_EXECUTABLE says otherwise: numpy
# comes from python3-numpy, which belongs to that interpreter, and another python3 earlier on
# PATH (pyenv, a virtual environment) would build a module that interpreter cannot import numpy
# into.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the module is built for")
endif()
if(NOT DEFINED GEOTRACE_PYTHON)
  find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module NumPy)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND)
    set(python_default ON)
  else()
    set(python_default OFF)
    message(STATUS "geotrace: no Python module (needs pybind11-dev, python3-dev and python3-numpy)")
  endif()
endif()
option(GEOTRACE_PYTHON "Build the Python module (needs pybind11, numpy and the Python headers)" ${python_default})
if(GEOTRACE_PYTHON)
  find_package(Python3 3.8 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
  find_package(pybind11 2.6 CONFIG REQUIRED)
endif()
if(GEOTRACE_PYTHON)
  # The libraries go into a shared module, so every target is position-independent.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
