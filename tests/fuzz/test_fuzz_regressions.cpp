// Replays every kept fuzz input (seed corpus and minimised crash inputs) through
// its harness: a parser that crashes or breaks an invariant aborts this test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "../../fuzz/harnesses.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<std::uint8_t> bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(FuzzRegressions, EveryKeptInputIsHandledCleanly) {
  int replayed = 0;
  for (const auto& t : invjac::fuzz::targets()) {
    for (const char* kind : {"corpus", "regressions"}) {
      const fs::path dir = fs::path(INVJAC_SOURCE_DIR) / "fuzz" / kind / t.name;
      if (!fs::is_directory(dir)) continue;
      for (const auto& entry : fs::directory_iterator(dir)) {
        if (!entry.is_regular_file()) continue;
        const auto data = bytes(entry.path());
        SCOPED_TRACE(entry.path().string());
        t.run(data.data(), data.size());
        ++replayed;
      }
    }
  }
  // The seed corpus is committed: an empty replay means the files went missing.
  EXPECT_GE(replayed, static_cast<int>(invjac::fuzz::targets().size()));
}

TEST(FuzzRegressions, HarnessesAcceptEmptyAndBinaryGarbage) {
  const std::uint8_t garbage[] = {0x00, 0xff, 0x7b, 0x22, 0x5b, 0x0a, 0x2c, 0x80, 0x49, 0x4e, 0x56, 0x4a};
  for (const auto& t : invjac::fuzz::targets()) {
    t.run(garbage, 0);
    t.run(garbage, sizeof garbage);
  }
  SUCCEED();
}
