# libFuzzer targets (clang only): one fuzz_<name> binary per harness.
# Configure with -DCMAKE_CXX_COMPILER=clang++ -DINVJAC_FUZZ=ON (scripts/fuzz.sh does).
set(INVJAC_FUZZ_TARGETS camera_json calibration target_json scenario_json csv groundtruth_csv poses_csv track_file tracker_model)
foreach(name ${INVJAC_FUZZ_TARGETS})
  add_executable(fuzz_${name} fuzz_main.cpp harnesses.cpp)
  target_compile_definitions(fuzz_${name} PRIVATE INVJAC_FUZZ_TARGET="${name}")
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE invjac::invjac)
endforeach()
