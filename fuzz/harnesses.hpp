#pragma once
// Fuzz harnesses for every parser of external data. Each takes arbitrary
// bytes, feeds them to one parser, and returns normally whether the parser
// accepted them or threw its documented exception; anything else (a crash, a
// sanitizer report, an unexpected exception type, an accepted input that
// violates the parser's own invariants) is a finding and aborts.
//
// The same harnesses run under libFuzzer (fuzz/fuzz_*.cpp, scripts/fuzz.sh)
// and, over the kept corpus and crash inputs, in the test suite (test_fuzz).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace invjac::fuzz {

using Harness = void (*)(const std::uint8_t* data, std::size_t size);

void cameraJson(const std::uint8_t* data, std::size_t size);
void calibration(const std::uint8_t* data, std::size_t size);  // any camera file format
void targetJson(const std::uint8_t* data, std::size_t size);
void scenarioJson(const std::uint8_t* data, std::size_t size);
void csv(const std::uint8_t* data, std::size_t size);
void groundTruthCsv(const std::uint8_t* data, std::size_t size);
void posesCsv(const std::uint8_t* data, std::size_t size);
void trackFile(const std::uint8_t* data, std::size_t size);
void trackerModel(const std::uint8_t* data, std::size_t size);

struct Target {
  const char* name;  // also the folder name under fuzz/corpus and fuzz/regressions
  Harness run;
};
const std::vector<Target>& targets();

}  // namespace invjac::fuzz
