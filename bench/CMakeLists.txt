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
# bench/invjac-*.cpp: timing apps with their own main (no Google Benchmark needed).
if(INVJAC_BUILD_APPS)
  file(GLOB INVJAC_TIMING_APPS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/invjac-*.cpp)
  foreach(src ${INVJAC_TIMING_APPS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE ${INVJAC_WARNINGS})
    target_link_libraries(${name} PRIVATE invjac::invjac invjac_cli nlohmann_json::nlohmann_json)
    target_compile_definitions(${name} PRIVATE INVJAC_VERSION="${PROJECT_VERSION}")  # --version
  endforeach()
endif()
# invjac-bench also scores ViSP's template trackers when the comparison
# library is built (ViSP found; compare/ is added before this folder).
if(TARGET invjac-bench AND TARGET invjac_compare)
  target_link_libraries(invjac-bench PRIVATE invjac_compare)
  target_compile_definitions(invjac-bench PRIVATE INVJAC_BENCH_VISP)
endif()
