// The private median helpers behind the robust scales and run summaries.
#include <gtest/gtest.h>

#include <vector>

#include "invjac/core/statistics.hpp"

namespace invjac {
namespace {

TEST(Statistics, MedianAveragesTheMiddlePairOfAnEvenCount) {
  EXPECT_EQ(median({}), 0.0);
  EXPECT_EQ(median({3.0}), 3.0);
  EXPECT_EQ(median({5.0, 1.0, 3.0}), 3.0);
  EXPECT_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
}

TEST(Statistics, UpperMedianReusesTheBuffer) {
  std::vector<float> v = {4.0f, 1.0f, 3.0f, 2.0f};
  v.reserve(16);
  const float* data = v.data();
  EXPECT_EQ(upperMedianInPlace(v), 3.0f);
  EXPECT_EQ(v.data(), data);
  EXPECT_EQ(v.size(), 4u);
  EXPECT_EQ(kMadToSigma<float>, 1.4826f);
}

}  // namespace
}  // namespace invjac
