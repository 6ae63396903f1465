// Every tracking options struct checks itself and names the field it
// refuses (the fronts then show their own names for it).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "invjac/core/field_names.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/tracker.hpp"

namespace invjac {
namespace {

template <typename Options>
std::string refusal(const Options& o) {
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(OptionsValidate, TheDefaultsAreValid) {
  EXPECT_EQ(refusal(TrackOptions{}), "");
  EXPECT_EQ(refusal(BaselineOptions{}), "");
  EXPECT_EQ(refusal(TrackerLearnOptions{}), "");
}

TEST(OptionsValidate, ABadFieldIsNamedWithItsValue) {
  TrackOptions t;
  t.cascade.iterations = 0;
  EXPECT_EQ(refusal(t), "CascadeOptions::iterations must be in [1, 1000], got 0");
  t = {};
  t.loss.min_correlation = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(refusal(t), "LossOptions::min_correlation must be in [-1, 1], got nan");
  t = {};
  t.alignment.points = 4;
  EXPECT_EQ(refusal(t), "AlignmentOptions::points must be at least 9, got 4");
  t = {};
  t.redetection.peaks = 0;
  EXPECT_EQ(refusal(t), "RedetectOptions::peaks must be at least 1, got 0");
  t = {};
  t.motion.max_rotation_total = 0.1;  // below the per-frame bound
  EXPECT_EQ(refusal(t), "MotionBounds::max_rotation_total must be at least 0.5, got 0.1");
  t = {};
  t.refinement.parameter_tolerance = -1;
  EXPECT_EQ(refusal(t), "PhotometricOptions::parameter_tolerance must be positive and finite, got -1");
  t = {};
  t.min_salient_agreement = 1.5;
  EXPECT_EQ(refusal(t), "TrackOptions::min_salient_agreement must be in [0, 1], got 1.5");
  BaselineOptions b;
  b.epsilon = std::numeric_limits<double>::infinity();
  EXPECT_EQ(refusal(b), "BaselineOptions::epsilon must be positive and finite, got inf");
  TrackerLearnOptions l;
  l.threads = -2;
  EXPECT_EQ(refusal(l), "TrackerLearnOptions::threads must be in [0, 1024] (0: all cores), got -2");
}

TEST(OptionsValidate, TheTrackersRefuseOptionsThatDoNotValidate) {
  TrackOptions t;
  t.loss.min_inliers = 2;
  EXPECT_THROW(HyperplaneTracker(TrackerLearnOptions{}, t), std::invalid_argument);
  BaselineOptions b;
  b.max_iterations = 0;
  EXPECT_THROW(EccTracker{b}, std::invalid_argument);
}

// Requests that cannot fit or cannot work are refused before allocating,
// with the number that matters: a model file's template size, the learning
// samples per level.
TEST(TrackerLearnOptionsLimits, AGigapixelTemplateIsRefusedWithTheMemoryNeeded) {
  TrackerLearnOptions c;
  c.template_width = 100000;
  c.template_height = 100000;
  EXPECT_EQ(refusal(c),
            "TrackerLearnOptions::template_width, template_height: a 100000x100000 template would need 40 GB per image "
            "(limit 16 Mpx)");
  c.template_width = c.template_height = 4000;  // 16 Mpx: accepted
  EXPECT_EQ(refusal(c), "");
}

TEST(TrackerLearnOptionsLimits, TooFewSamplesNameTheMinimum) {
  TrackerLearnOptions c;
  c.samples_per_level = 15;
  EXPECT_EQ(refusal(c),
            "TrackerLearnOptions::samples_per_level: 15 learning samples per level cannot determine the 8 parameters of the "
            "homography warp; at least 16 are needed");
  c.samples_per_level = 16;
  EXPECT_EQ(refusal(c), "");
  c.points = 8;
  EXPECT_EQ(refusal(c), "TrackerLearnOptions::points must be at least 9, got 8");
}

TEST(FieldNames, AFrontShowsItsOwnNames) {
  const FieldNames flags = {{"LossOptions::min_inliers", "--min-inliers"},
                            {"TrackRequest::camera", "--camera"},
                            {"TrackRequest::camera_path", "--camera-file"}};
  EXPECT_EQ(renameFields("LossOptions::min_inliers must be in [0, 1], got 2", flags), "--min-inliers must be in [0, 1], got 2");
  // A field is not taken for the start of a longer one, and every occurrence is renamed.
  EXPECT_EQ(renameFields("TrackRequest::camera_path or TrackRequest::camera, not TrackRequest::camera_paths", flags),
            "--camera-file or --camera, not TrackRequest::camera_paths");
  EXPECT_EQ(renameFields("nothing to rename", flags), "nothing to rename");
}

}  // namespace
}  // namespace invjac
