// Requests that cannot fit or cannot work are refused before allocating,
// with the number that matters (track/model): a model file's
// template size, the learning samples per level.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "invjac/track/model.hpp"

namespace invjac {
namespace {

std::string refusal(const LearnConfig& c) {
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(LearnConfigLimits, AGigapixelTemplateIsRefusedWithTheMemoryNeeded) {
  LearnConfig c;
  c.template_width = 100000;
  c.template_height = 100000;
  EXPECT_EQ(refusal(c), "LearnConfig::template_width, template_height: a 100000x100000 template would need 40 GB per image (limit 16 Mpx)");
  c.template_width = c.template_height = 4000;  // 16 Mpx: accepted
  EXPECT_EQ(refusal(c), "");
}

TEST(LearnConfigLimits, TooFewSamplesNameTheMinimum) {
  LearnConfig c;
  c.samples_per_level = 15;
  EXPECT_EQ(refusal(c),
            "LearnConfig::samples_per_level: 15 learning samples per level cannot determine the 8 parameters of the "
            "homography warp; at least 16 are needed");
  c.samples_per_level = 16;
  EXPECT_EQ(refusal(c), "");
  c.points = 8;
  EXPECT_EQ(refusal(c), "LearnConfig::points must be at least 9, got 8");
}

}  // namespace
}  // namespace invjac
