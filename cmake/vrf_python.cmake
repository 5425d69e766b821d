# The Python module (python/): pybind11 and the Python headers from Debian. VRF_PYTHON defaults
# to ON when both are found, except in the sanitizer and fuzz builds: an instrumented module
# cannot be imported into the uninstrumented interpreter.
set(vrf_python_default OFF)
if(NOT VRF_SANITIZE AND NOT VRF_FUZZ)
  # Debian's interpreter, which python3-numpy and python3-pytest install into, unless the caller
  # names another (a pyenv or virtualenv python3 earlier on PATH has neither).
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
    if(pybind11_FOUND)
      set(vrf_python_default ON)
    endif()
  endif()
endif()
option(VRF_PYTHON "Build the Python module (python/, needs pybind11 and the Python headers)" ${vrf_python_default})
if(VRF_PYTHON)
  if(NOT Python3_FOUND)
    find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
  endif()
  find_package(pybind11 CONFIG REQUIRED)
  # The module links the static module libraries into a shared object: they must be position
  # independent. -fno-semantic-interposition keeps GCC inlining and calling the libraries'
  # functions directly, as it does without -fPIC (nothing interposes symbols of vrf).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(vrf_options INTERFACE -fno-semantic-interposition)
  endif()
endif()
