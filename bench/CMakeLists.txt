# Benchmarks (Google Benchmark), one file per hot path: bench/<name>_bench.cpp.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source IN LISTS bench_sources)
  get_filename_component(bench_name ${source} NAME_WE)
  add_executable(${bench_name} ${source})
  target_link_libraries(${bench_name} PRIVATE vrf::app vrf::parallel benchmark::benchmark)
endforeach()
