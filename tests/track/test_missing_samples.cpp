// Samples the prediction must leave out: part of the target covered by an
// occluder, or outside the frame. The cascade then predicts from the present
// samples alone (learn/missing_features.hpp) instead of reading the occluder
// or the frame border as template motion.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "invjac/core/random.hpp"
#include "invjac/track/tracker.hpp"
#include "track/cascade.hpp"
#include "synthetic.hpp"

namespace invjac {
namespace {

using testing::offsetQuad;

class MissingSamples : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    TrackerLearnOptions c;
    c.progress = false;
    c.threads = 2;
    // The cascade alone, down to its finest levels (the tracker's final
    // alignment is off in these passes): what the missing samples cost it.
    c.ranges = {0.25, 0.12, 0.06, 0.03, 0.015, 0.0075};
    model_ = new TrackerModel(learnTrackerModel(texturedFrame(exampleQuad()), exampleQuad(), c));
  }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  // The same model without its precision matrices: missing samples are
  // then zeroed (as for a model read from a format-1 file).
  static TrackerModel withoutPrecision() {
    TrackerModel m = *model_;
    for (CascadeLevel& l : m.levels) l.precision.resize(0, 0);
    return m;
  }
  // A tracker placed on the first frame.
  static HyperplaneTracker placed(TrackerModel m) {
    HyperplaneTracker t(std::move(m));
    t.initialize(texturedFrame(exampleQuad()), exampleQuad());
    return t;
  }
  static TrackerModel* model_;
};
TrackerModel* MissingSamples::model_ = nullptr;

// Corner errors of one pass (robust or not) from `start` on frames made by
// make_frame for a few random corner displacements (up to 6 px).
struct AlignErrors {
  double worst = 0, mean = 0, median = 0;
  int over_1px = 0;  // trials that ended more than 1 px off
};
template <typename MakeFrame>
AlignErrors alignErrors(const HyperplaneTracker& t, const MakeFrame& make_frame, bool robust,
                        const Corners& start = exampleQuad()) {
  Rng rng(11);
  // The same 8 starts under the sanitizers too: a pass costs milliseconds,
  // and a median of fewer starts does not measure the same thing.
  const int trials = 8;
  std::vector<double> errors;
  for (int k = 0; k < trials; ++k) {
    Eigen::Matrix<double, 8, 1> d;
    for (int i = 0; i < 8; ++i) d(i) = rng.uniform(-6.0, 6.0);
    const auto [frame, truth] = make_frame(d);
    const WarpState s = Cascade(t.model(), t.warp(), CascadeOptions{}, false).run(frame, t.warp().fromCorners(start), robust).state;
    errors.push_back(cornerError(t.warp().imageCorners(s), truth));
  }
  AlignErrors e;
  for (double x : errors) e.worst = std::max(e.worst, x), e.mean += x / trials, e.over_1px += x > 1.0;
  std::sort(errors.begin(), errors.end());
  e.median = errors[errors.size() / 2];
  return e;
}

// A high-contrast striped bar over a quarter of the template.
TEST_F(MissingSamples, RobustPassIgnoresAnOccluder) {
  auto occluded = [](const Eigen::Matrix<double, 8, 1>& d) {
    const Corners truth = offsetQuad(exampleQuad(), d);
    cv::Mat f = texturedFrame(truth);
    for (int y = 250; y < 350; ++y)
      for (int x = 200; x < 330; ++x) f.at<unsigned char>(y, x) = ((x / 4) % 2) ? 250 : 20;
    return std::make_pair(f, truth);
  };
  const HyperplaneTracker with = placed(*model_), without = placed(withoutPrecision());
  const AlignErrors robust = alignErrors(with, occluded, true), zeroed = alignErrors(without, occluded, true),
                    plain = alignErrors(with, occluded, false);
  std::printf("occluder: robust %.3f / %.3f px (%d over 1 px), zeroed %.3f / %.3f px, plain %.3f / %.3f px (median / worst)\n",
              robust.median, robust.worst, robust.over_1px, zeroed.median, zeroed.worst, plain.median, plain.worst);
  // One pass from up to 6 px off with the occluder over a quarter of the
  // template: over seven learning seeds the median ended at 0.08-0.47 px
  // and 0 to 2 of the 8 starts ended over 1 px (the robust pass can reject
  // the wrong samples while the whole template is still misaligned; the
  // tracker runs it from the first pass's result, not from 6 px off).
  EXPECT_LT(robust.median, 0.6);
  EXPECT_LE(robust.over_1px, 2);
  // Leaving the occluded samples out beats reading them (plain) and beats
  // zeroing their residuals (measured: 0.16 px against 20 and 5.8 px).
  EXPECT_LT(robust.median, 0.1 * plain.median);
  EXPECT_LT(robust.median, 0.3 * zeroed.median);
}

// The target partly out of the frame: a third of the samples fall outside.
TEST_F(MissingSamples, TargetPartlyOutOfTheFrame) {
  auto cut = [](const Eigen::Matrix<double, 8, 1>& d) {
    Corners truth = offsetQuad(exampleQuad(), d);
    for (auto& c : truth) c.x() += 280;  // the template spans x in [500, 700] of a 640-wide frame
    const cv::Mat f = texturedFrame(truth);
    return std::make_pair(f, truth);
  };
  Corners start = exampleQuad();
  for (auto& c : start) c.x() += 280;
  const HyperplaneTracker with = placed(*model_), without = placed(withoutPrecision());
  const AlignErrors e = alignErrors(with, cut, false, start), zeroed = alignErrors(without, cut, false, start);
  std::printf("out of frame: %.3f / %.3f px, zeroed %.3f / %.3f px (worst / mean)\n", e.worst, e.mean, zeroed.worst,
              zeroed.mean);
  // Measured over six learning seeds: worst 0.13-0.83 px, mean 0.08-0.18 px
  // against 0.97-1.61 px when the missing samples are zeroed.
  EXPECT_LT(e.worst, 1.0);
  EXPECT_LT(e.mean, 0.2);
  EXPECT_LT(e.mean, 0.3 * zeroed.mean);
}

// A tracker given a model but not yet placed on a frame has no warp: asking
// it to align is a usage error, not a crash.
TEST_F(MissingSamples, AlignBeforeInitializeIsAClearError) {
  const HyperplaneTracker t(*model_);
  const cv::Mat f = texturedFrame(exampleQuad());
  EXPECT_THROW(t.align(f, WarpState{}), std::logic_error);
  EXPECT_THROW(t.match(f, WarpState{}), std::logic_error);
  EXPECT_THROW(t.warp(), std::logic_error);
}

}  // namespace
}  // namespace invjac
