cmake_minimum_required(VERSION 3.25)
project(vrf VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Virtual rheoscopic fluid renderer for unstructured hexahedral meshes")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VRF_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VRF_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(VRF_FUZZ "Build libFuzzer targets (clang only)" OFF)
set(VRF_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

include(cmake/vrf_warnings.cmake)
include(cmake/vrf_dependencies.cmake)
include(cmake/vrf_python.cmake)

add_subdirectory(src)
if(VRF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VRF_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(VRF_PYTHON)
  add_subdirectory(python)  # after enable_testing(): it registers the pytest suite
endif()
