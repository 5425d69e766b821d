# One GoogleTest executable per test file (tests/<module>/<concept>_test.cpp), so a module's tests
# build and run on their own. Test data lives beside the tests (tests/corpus, tests/data).
include(GoogleTest)

file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB support_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(vrf_test_support STATIC ${support_sources})
target_include_directories(vrf_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vrf_test_support PUBLIC vrf::app GTest::gtest)
target_link_libraries(vrf_test_support PRIVATE TBB::tbb)  # support/explicit_arena.cpp only
target_compile_definitions(vrf_test_support PRIVATE VRF_EXECUTABLE_PATH="$<TARGET_FILE:vrf>"
                                                    VRF_MPIEXEC_PATH="${MPIEXEC_EXECUTABLE}")

foreach(source IN LISTS test_sources)
  get_filename_component(test_name ${source} NAME_WE)
  add_executable(${test_name} ${source})
  target_link_libraries(${test_name} PRIVATE vrf_test_support GTest::gtest_main)
  target_compile_definitions(${test_name} PRIVATE
    VRF_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    VRF_EXECUTABLE="$<TARGET_FILE:vrf>"
    VRF_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  if(source MATCHES "/tests/app/")
    add_dependencies(${test_name} vrf)  # CLI tests run the executable
  endif()
  if(test_name STREQUAL "distributed_render_test" OR test_name STREQUAL "cell_data_render_test")
    # Each case runs mpirun with up to 8 ranks oversubscribed on the machine's cores: alone, so
    # that a loaded runner cannot stretch it past its timeout.
    gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 120
                         PROPERTIES ENVIRONMENT "VRF_TEST_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}"
                                    RUN_SERIAL TRUE PROCESSORS 8 LABELS mpi)
  else()
    gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 120
                         PROPERTIES ENVIRONMENT "VRF_TEST_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
endforeach()

# The traversal tests once more on the face walk's portable exit kernel (the run above takes the
# AVX2 one where the CPU has it; cell_exit_test.h).
gtest_discover_tests(cell_traversal_test TEST_SUFFIX .portable DISCOVERY_TIMEOUT 120
                     PROPERTIES ENVIRONMENT "VRF_TEST_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR};VRF_EXIT_KERNEL=portable")

# The hostile-input test writes zlib bombs itself.
target_link_libraries(hostile_input_test PRIVATE ZLIB::ZLIB)

add_executable(mpi_binary_swap ${CMAKE_CURRENT_SOURCE_DIR}/parallel/mpi_binary_swap_main.cpp)
target_link_libraries(mpi_binary_swap PRIVATE vrf::parallel)
# Open MPI refuses root and more ranks than cores, and pins np <= 2 to one core; other MPIs ignore these.
set(vrf_mpi_test_env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_hwloc_base_binding_policy=none)
foreach(np 1 2 3 4 5 8)
  add_test(NAME mpi_binary_swap_np${np}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} ${MPIEXEC_PREFLAGS}
                   $<TARGET_FILE:mpi_binary_swap> ${MPIEXEC_POSTFLAGS})
  set_tests_properties(mpi_binary_swap_np${np} PROPERTIES PROCESSORS ${np} TIMEOUT 60 LABELS mpi
                       ENVIRONMENT "${vrf_mpi_test_env}")
endforeach()
# Fault injection: rank np-1 throws; every rank must end non-zero, the message printed once.
# Chunked MPI messages: 100-byte chunks (messages of any length) and 16-byte chunks (every
# message a whole number of chunks, so each ends with an empty one).
foreach(case "3;100" "4;16")
  list(GET case 0 np)
  list(GET case 1 chunk)
  add_test(NAME mpi_binary_swap_chunked_np${np}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} ${MPIEXEC_PREFLAGS}
                   $<TARGET_FILE:mpi_binary_swap> ${MPIEXEC_POSTFLAGS} --chunk ${chunk})
  set_tests_properties(mpi_binary_swap_chunked_np${np} PROPERTIES PROCESSORS ${np} TIMEOUT 60 LABELS mpi
                       ENVIRONMENT "${vrf_mpi_test_env}")
endforeach()
foreach(np 1 3)
  math(EXPR fail "${np} - 1")
  add_test(NAME mpi_binary_swap_abort_np${np}
           COMMAND ${CMAKE_COMMAND}
             "-DCOMMAND=${MPIEXEC_EXECUTABLE};${MPIEXEC_NUMPROC_FLAG};${np};${MPIEXEC_PREFLAGS};$<TARGET_FILE:mpi_binary_swap>;${MPIEXEC_POSTFLAGS};--fail-rank;${fail}"
             "-DMESSAGE=injected failure on rank ${fail}" -DTIMEOUT=30
             -P ${CMAKE_CURRENT_SOURCE_DIR}/parallel/expect_mpi_abort.cmake)
  set_tests_properties(mpi_binary_swap_abort_np${np} PROPERTIES PROCESSORS ${np} TIMEOUT 60
                       LABELS mpi ENVIRONMENT "${vrf_mpi_test_env}")
endforeach()

# bench/threads-vs-ranks: the splits of 4 cores, in order, with the baseline; no MPI run.
add_test(NAME threads_vs_ranks_dry_run
         COMMAND ${CMAKE_SOURCE_DIR}/bench/threads-vs-ranks --dry-run --cores 4 --bind none
                 --reps 2 --vrf $<TARGET_FILE:vrf> --set image.width=64)
set_tests_properties(threads_vs_ranks_dry_run PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION
  "# splits 4x1 binding=none x2\n[^\n]*--bind-to none [^\n]*-np 4 [^\n]* render [^\n]*--threads 1 [^\n]*--timings [^\n]*--set image.width=64 -o .*# splits 2x2 .*# splits 1x4 .*# baseline 1x1 ")

# The ParaView / VisIt scripts' shared helpers, run against vrf (ParaView and VisIt themselves
# are not needed); the scripts themselves must at least compile.
find_program(VRF_PYTHON3 python3)
if(VRF_PYTHON3)
  add_test(NAME vrf_scene_tools_py
           COMMAND ${VRF_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/tools/vrf_scene_tools_test.py $<TARGET_FILE:vrf>
                   ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME reference_scripts_compile
           COMMAND ${VRF_PYTHON3} -c "import ast, sys; [ast.parse(open(f).read(), f) for f in sys.argv[1:]]"
                   ${CMAKE_SOURCE_DIR}/tools/paraview_render.py ${CMAKE_SOURCE_DIR}/tools/visit_render.py
                   ${CMAKE_SOURCE_DIR}/tools/vrf_scene_tools.py)
  set_tests_properties(vrf_scene_tools_py reference_scripts_compile PROPERTIES TIMEOUT 60)
endif()

if(VRF_FUZZ)
  file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/*_fuzz.cpp)
  foreach(source IN LISTS fuzz_sources)
    get_filename_component(fuzz_name ${source} NAME_WE)
    add_executable(${fuzz_name} ${source})
    # vrf::app brings every module, so targets for any reader (scene, camera, images) link.
    target_link_libraries(${fuzz_name} PRIVATE vrf::app)
    target_link_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
    target_compile_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
  endforeach()
  # The scene parser and the camera files live above io.
  foreach(fuzz_name scene_fuzz camera_file_fuzz)
    target_link_libraries(${fuzz_name} PRIVATE vrf::interchange)
  endforeach()
endif()

# The TSan stage's proof that it can fail (tools/test.sh): a race TSan must report.
if(VRF_SANITIZE STREQUAL "thread")
  add_executable(tsan_race_canary tsan/race_canary.cpp)
  target_link_libraries(tsan_race_canary PRIVATE vrf::core)
endif()

# Multi-step Exodus II and CGNS fixtures are written by the formats' own libraries (tests/fixtures).
target_sources(stored_steps_render_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/stored_step_files.cpp)
target_link_libraries(stored_steps_render_test PRIVATE vrf_exodusii vrf_cgns)
