// The private median helpers behind the robust scales and run summaries.
#include <gtest/gtest.h>

#include <random>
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

// The histogram's answer is nth_element's, exactly: on few values, on ties,
// on zeros and on values far beyond the mean (they share the last bin).
TEST(Statistics, UpperMedianOfNonNegativeIsTheUpperMedian) {
  std::mt19937 rng(11);
  std::exponential_distribution<float> residual(0.2f);
  std::vector<float> scratch;
  for (const std::size_t n : {1u, 2u, 63u, 64u, 65u, 400u, 1601u}) {
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<float> v(n);
      for (float& x : v) x = residual(rng);
      if (trial % 4 == 1)
        for (std::size_t k = 0; k < n; k += 3) v[k] = 0.0f;  // many zeros (exact matches)
      if (trial % 4 == 2)
        for (std::size_t k = 0; k < n; k += 5) v[k] = 2.5f;  // ties
      if (trial % 4 == 3 && n > 2) v[0] = v[1] = 1e6f;       // outliers far beyond the mean
      std::vector<float> a = v, b = v;
      EXPECT_EQ(upperMedianOfNonNegative(a, scratch), upperMedianInPlace(b)) << n << " values, trial " << trial;
    }
  }
  std::vector<float> zeros(100, 0.0f);
  EXPECT_EQ(upperMedianOfNonNegative(zeros, scratch), 0.0f);
}

}  // namespace
}  // namespace invjac
