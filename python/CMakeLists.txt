# The Python module `vrf`: bindings over the C++ modules (io, mesh, render, orientation, image),
# built as build/<preset>/python/vrf.<abi>.so so that `PYTHONPATH=build/release/python` imports it.
# NO_EXTRAS: no link-time optimisation (GCC 12 reports a false -Wstringop-overflow inside std::string
# when LTO inlines across the libraries) and no stripping.
pybind11_add_module(vrf_python MODULE NO_EXTRAS vrf_module.cpp)
target_link_libraries(vrf_python PRIVATE vrf::render vrf::orientation vrf::io vrf::image vrf::core
                                         nlohmann_json::nlohmann_json)
set_target_properties(vrf_python PROPERTIES OUTPUT_NAME vrf
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)

# The Python tests (tests/python/test_*.py, pytest) run against the module just built and the
# vrf executable (for the CLI comparisons).
if(VRF_BUILD_TESTS)
  add_test(NAME python_module
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_module PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;VRF_EXECUTABLE=$<TARGET_FILE:vrf>;VRF_TEST_SOURCE_DIR=${PROJECT_SOURCE_DIR}/tests")
endif()
