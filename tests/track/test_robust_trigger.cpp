// When the robust pass runs: on frames that match as well as the last good
// ones it is skipped, even when noise keeps every match under 0.99 (real
// footage), and an occluder that spoils the match brings it back.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "invjac/track/tracker.hpp"
#include "invjac/track/warp.hpp"
#include "synthetic.hpp"

namespace invjac {
namespace {

TEST(RobustPass, SkippedOnUsualNoiseAndRunUnderAnOccluder) {
  const int n = 30, occluded_from = 18;
  const Corners q0 = exampleQuad();
  auto truth = [&](int k) {
    Corners q = q0;
    for (auto& c : q) c += Eigen::Vector2d(1.2 * k, 0.5 * k);
    return q;
  };
  cv::RNG rng(3);
  auto frame = [&](int k) {
    cv::Mat f = texturedFrame(truth(k));
    // Sensor noise: every match ends near 0.95, as on hand-held video.
    cv::Mat noise(f.size(), CV_16S);
    rng.fill(noise, cv::RNG::NORMAL, 0, 14);
    cv::Mat noisy;
    f.convertTo(noisy, CV_16S);
    noisy += noise;
    noisy.convertTo(f, CV_8U);
    if (k >= occluded_from) {
      // A bright bar over a twelfth of the template, moving with it.
      const Corners q = truth(k);
      const int x = static_cast<int>(0.5 * (q[0].x() + q[1].x()));
      cv::rectangle(f, cv::Rect(x, static_cast<int>(q[0].y()) - 20, 16, 300), cv::Scalar(180), cv::FILLED);
    }
    return f;
  };
  TrackerLearnOptions learn;
  learn.threads = 2;
  learn.points = 196;
  TrackOptions never;
  never.robust_below = 0;
  HyperplaneTracker usual(learn, TrackOptions{}), plain(learn, never);
  const cv::Mat first = frame(0);
  usual.initialize(first, q0);
  plain.initialize(first, q0);
  int skipped = 0, clean = 0, robust = 0;
  for (int k = 1; k < n; ++k) {
    const cv::Mat f = frame(k);
    const TrackStep a = usual.track(f), b = plain.track(f);
    ASSERT_TRUE(a.ok()) << "frame " << k << ": " << a.reason;
    EXPECT_LT(cornerError(a.corners, truth(k)), 1.0) << "frame " << k;
    EXPECT_LT(a.correlation, 0.99) << "frame " << k << ": the noise should keep the match under 0.99";
    if (k < occluded_from) {
      ++clean;
      // Same work as a tracker without the robust pass: it did not run.
      if (a.iterations == b.iterations) ++skipped;
    } else if (a.iterations > b.iterations) {
      ++robust;
    }
  }
  EXPECT_GE(skipped, clean - 3) << "the robust pass ran on frames that matched as usual";
  EXPECT_GE(robust, n - occluded_from - 2) << "the occluder did not bring the robust pass back";
}

}  // namespace
}  // namespace invjac
