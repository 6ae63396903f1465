// libFuzzer entry point for one harness, chosen at build time by INVJAC_FUZZ_TARGET.
#include <cstring>

#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const invjac::fuzz::Harness run = [] {
    for (const auto& t : invjac::fuzz::targets())
      if (std::strcmp(t.name, INVJAC_FUZZ_TARGET) == 0) return t.run;
    return invjac::fuzz::Harness{nullptr};
  }();
  if (run) run(data, size);
  return 0;
}
