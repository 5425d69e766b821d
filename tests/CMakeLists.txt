# One GoogleTest executable per test file (tests/<module>/<concept>_test.cpp), so a module's tests
# build and run on their own. Test data lives beside the tests (tests/corpus, tests/data).
include(GoogleTest)

file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB support_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(vrf_test_support STATIC ${support_sources})
target_include_directories(vrf_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vrf_test_support PUBLIC vrf::app GTest::gtest)
target_compile_definitions(vrf_test_support PRIVATE VRF_EXECUTABLE_PATH="$<TARGET_FILE:vrf>")

foreach(source IN LISTS test_sources)
  get_filename_component(test_name ${source} NAME_WE)
  add_executable(${test_name} ${source})
  target_link_libraries(${test_name} PRIVATE vrf_test_support GTest::gtest_main)
  target_compile_definitions(${test_name} PRIVATE
    VRF_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    VRF_EXECUTABLE="$<TARGET_FILE:vrf>")
  if(source MATCHES "/tests/app/")
    add_dependencies(${test_name} vrf)  # CLI tests run the executable
  endif()
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 120
                       PROPERTIES ENVIRONMENT "VRF_TEST_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}")
endforeach()

if(VRF_FUZZ)
  file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/*_fuzz.cpp)
  foreach(source IN LISTS fuzz_sources)
    get_filename_component(fuzz_name ${source} NAME_WE)
    add_executable(${fuzz_name} ${source})
    target_link_libraries(${fuzz_name} PRIVATE vrf::io)
    target_link_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
    target_compile_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
