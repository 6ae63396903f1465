# bench/bench_*.cpp: Google Benchmark micro-benchmarks (when the library is present).
# bench/invjac-*.cpp are timing apps with their own main (ratios against baselines).
if(benchmark_FOUND)
  file(GLOB INVJAC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
  foreach(src ${INVJAC_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE ${INVJAC_WARNINGS})
    target_link_libraries(${name} PRIVATE invjac::invjac benchmark::benchmark)
  endforeach()
endif()
