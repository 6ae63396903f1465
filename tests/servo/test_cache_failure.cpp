// A cache that cannot be written is a warning, not the run's failure
// (servo/matrix_cache); an unreadable one is a miss.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <utility>
#include <vector>

#include <sstream>

#include "../common/temp_dir.hpp"
#include "invjac/servo/matrix_cache.hpp"

namespace invjac {
namespace {

TEST(MatrixCache, AFileInTheWayIsAWarningAndAMiss) {
  const testing::TempDir d("cache_failure");
  std::ofstream(d / "afile") << "not a folder\n";
  const MatrixCache cache(d / "afile/invjac");
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(2, 3);
  ::testing::internal::CaptureStderr();
  EXPECT_FALSE(cache.store("jplus-intensity", "key", M));
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("warning: the learned matrix is not cached"), std::string::npos) << err;
  EXPECT_FALSE(cache.load("jplus-intensity", "key").has_value());
  // A usable folder stores and loads it back.
  const MatrixCache ok(d / "cache");
  EXPECT_TRUE(ok.store("jplus-intensity", "key", M));
  const auto back = ok.load("jplus-intensity", "key");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(*back, M);
}

// A damaged entry is never used: every kind of damage is a miss with a
// warning, and the next store replaces the entry.
TEST(MatrixCache, ADamagedEntryIsAWarnedMissAndIsReplaced) {
  const testing::TempDir d("cache_damage");
  const MatrixCache cache(d / "cache");
  Eigen::MatrixXd M(6, 40);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = 0.001 * static_cast<double>(i) - 0.1;
  ASSERT_TRUE(cache.store("jplus-intensity", "key", M));
  const std::string file = cache.path("jplus-intensity", "key");
  const std::string good = [&] {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  const std::size_t dims = 24 + 3;  // magic, hash, key length, the 3-byte key
  auto withInt64 = [&](std::size_t offset, std::int64_t v) {
    std::string b = good;
    std::memcpy(b.data() + offset, &v, sizeof v);
    return b;
  };
  std::string flipped = good;
  flipped[dims + 16 + 100] = static_cast<char>(flipped[dims + 16 + 100] ^ 0x10);  // one bit of one double
  std::string zeroed_matrix = good;
  std::fill(zeroed_matrix.begin() + static_cast<std::ptrdiff_t>(dims + 16), zeroed_matrix.end() - 8, '\0');
  const std::vector<std::pair<std::string, std::string>> damage = {
      {"zeroed file", std::string(good.size(), '\0')},
      {"zeroed matrix", zeroed_matrix},
      {"one bit flipped", flipped},
      {"truncated", good.substr(0, good.size() / 2)},
      {"truncated header", good.substr(0, 20)},
      {"empty", ""},
      {"rows of 2^32", withInt64(dims, std::int64_t{1} << 32)},
      {"cols of 2^32", withInt64(dims + 8, std::int64_t{1} << 32)},
      {"rows x cols overflowing", withInt64(dims, std::int64_t{1} << 32).replace(dims + 8, 8, withInt64(dims + 8, std::int64_t{1} << 32), dims + 8, 8)},
      {"negative rows", withInt64(dims, -6)},
      {"key length of 2^62", withInt64(16, std::int64_t{1} << 62)},
      {"trailing bytes", good + "xx"},
  };
  for (const auto& [what, bytes] : damage) {
    SCOPED_TRACE(what);
    { std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes; }
    ::testing::internal::CaptureStderr();
    EXPECT_FALSE(cache.load("jplus-intensity", "key").has_value());
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("warning: cache entry " + file + " is damaged"), std::string::npos) << err;
    // Learned again and stored: the entry is whole once more.
    ASSERT_TRUE(cache.store("jplus-intensity", "key", M));
    const auto back = cache.load("jplus-intensity", "key");
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(*back, M);
  }
  // The previous format: a silent miss.
  ::testing::internal::CaptureStderr();
  std::string v1 = good;
  v1[7] = '1';
  { std::ofstream(file, std::ios::binary | std::ios::trunc) << v1; }
  EXPECT_FALSE(cache.load("jplus-intensity", "key").has_value());
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

}  // namespace
}  // namespace invjac
