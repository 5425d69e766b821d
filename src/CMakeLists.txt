# One static library per module, linked in a one-way order:
#   core <- mesh <- io <- gen;  json <- io   (.series time series are JSON)
#   core <- image                      (OpenEXR, libpng, libtiff live here only)
#   mesh <- field <- orientation       (GSL lives in orientation only)
#   mesh <- accel                      (Embree lives here only)
#   core <- json                       (the strict JSON reader over nlohmann::json)
#   core, image <- parallel             (MPI lives in parallel/mpi_communicator.cpp only)
#   mesh, io, gen, parallel <- distributed   (data-parallel loading; knows nothing of rendering)
#   accel, orientation, field, image, io, parallel, distributed, json <- render <- interchange <- app
# Each module's sources are every .cpp in src/<module>/.
function(vrf_add_module name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  list(FILTER sources EXCLUDE REGEX ".*/main\\.cpp$")
  if(sources)
    add_library(vrf_${name} STATIC ${sources})
    target_include_directories(vrf_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                               PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${name})
    target_link_libraries(vrf_${name} PUBLIC vrf_options ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  else()
    # A module whose sources are not written yet: keep the dependency graph intact.
    add_library(vrf_${name} INTERFACE)
    target_include_directories(vrf_${name} INTERFACE ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(vrf_${name} INTERFACE vrf_options ${ARG_DEPS})
  endif()
  add_library(vrf::${name} ALIAS vrf_${name})
endfunction()

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/core/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/vrf/core/version_config.h @ONLY)

vrf_add_module(core DEPS Eigen3::Eigen PRIVATE_DEPS TBB::tbb)
target_include_directories(vrf_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
vrf_add_module(mesh DEPS vrf::core)
# Exodus II and CGNS are included only by src/io/exodus_reader.cpp and src/io/cgns_reader.cpp;
# io reads .series time series (JSON) with the strict parser of json, which needs only core.
vrf_add_module(io DEPS vrf::mesh PRIVATE_DEPS vrf::json pugixml::pugixml ZLIB::ZLIB vrf_libdeflate vrf_exodusii vrf_cgns)
vrf_add_module(gen DEPS vrf::io)
vrf_add_module(image DEPS vrf::core PRIVATE_DEPS OpenEXR::OpenEXR PNG::PNG TIFF::TIFF)
vrf_add_module(field DEPS vrf::mesh)
# The nodal gradient's AVX2 kernel: its own translation unit, without FMA and without contraction
# (bitwise the portable code's sums), called only where the CPU has AVX2 (field/gradient.cpp).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/field/gradient_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off")
  target_compile_definitions(vrf_field PRIVATE VRF_GRADIENT_KERNEL_AVX2=1)
endif()
vrf_add_module(orientation DEPS vrf::field PRIVATE_DEPS GSL::gsl)
# The per-sample eigen state is short scalar code on 3x3 matrices: at baseline x86-64 (SSE2) the
# straight-line vectorizer turns it into more shuffles than arithmetic (callgrind: +40 % there).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/orientation/eigen_sample.cpp PROPERTIES COMPILE_OPTIONS "-fno-tree-slp-vectorize")
# The same state built for AVX2 + FMA, chosen at run time (eigen_sample.cpp): -8 % instructions per eigen frame.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/orientation/eigen_sample_avx2.cpp PROPERTIES COMPILE_OPTIONS "-fno-tree-slp-vectorize;-mavx2;-mfma")
  target_compile_definitions(vrf_orientation PRIVATE VRF_EIGEN_SAMPLE_AVX2=1)
endif()
vrf_add_module(accel DEPS vrf::mesh PRIVATE_DEPS embree)
# The watertight edge functions rely on exact, uncontracted arithmetic (no FMA contraction).
target_compile_options(vrf_accel PRIVATE -ffp-contract=off)
# The face walk's AVX2 exit kernel: its own translation unit, called only where the CPU has AVX2
# and FMA (accel/cell_exit_test.cpp checks at run time); the rest stays baseline x86-64.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/accel/exit_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  target_compile_definitions(vrf_accel PRIVATE VRF_EXIT_KERNEL_AVX2=1)
endif()
vrf_add_module(parallel DEPS vrf::image vrf::core PRIVATE_DEPS MPI::MPI_CXX)  # only mpi_communicator.cpp includes MPI
vrf_add_module(distributed DEPS vrf::gen vrf::io vrf::mesh vrf::parallel)
vrf_add_module(json DEPS vrf::core nlohmann_json::nlohmann_json)
vrf_add_module(render DEPS vrf::accel vrf::orientation vrf::field vrf::image vrf::io vrf::gen vrf::parallel
               vrf::distributed vrf::json PRIVATE_DEPS nlohmann_json::nlohmann_json)
# Camera exchange with VisIt and ParaView (JSON, .session and .pvcc files).
vrf_add_module(interchange DEPS vrf::render vrf::json PRIVATE_DEPS pugixml::pugixml)

# The app module holds the subcommands; the executable is a thin main().
vrf_add_module(app DEPS vrf::interchange vrf::render vrf::gen vrf::io vrf::orientation vrf::field vrf::image
               CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(vrf_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)

add_executable(vrf app/main.cpp)
target_link_libraries(vrf PRIVATE vrf::app)
set_target_properties(vrf PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
