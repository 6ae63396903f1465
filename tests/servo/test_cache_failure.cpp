// A cache that cannot be written is a warning, not the run's failure
// (servo/matrix_cache); an unreadable one is a miss.
#include <gtest/gtest.h>

#include <fstream>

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

}  // namespace
}  // namespace invjac
