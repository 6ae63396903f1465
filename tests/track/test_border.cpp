// Templates that touch or cross the image border (docs/tracker.md,
// "Templates at the border"): accepted, learned from the samples on the
// first frame only, tracked against ground truth; mostly-outside ones and
// the baselines that need the whole template say why they refuse.
#include <gtest/gtest.h>

#include <filesystem>

#include "invjac/io/frame_source.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/learning.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/tracker.hpp"
#include "synthetic.hpp"
#include "../common/errors.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

using testing::errorOf;

// datasets/slow seen through a window [0, width) whose right edge cuts the
// template on frame 0 (the target then moves left, back into the window).
struct CroppedSequence {
  std::vector<cv::Mat> frames;
  std::vector<Corners> truth;
};

CroppedSequence croppedSlow(int width, int frames) {
  const fs::path dir = fs::path(INVJAC_SOURCE_DIR) / "datasets" / "slow";
  const std::vector<TrackRow> gt = readCornerTrack((dir / "groundtruth.csv").string());
  FrameSource source(dir.string());
  CroppedSequence seq;
  cv::Mat gray;
  for (int k = 0; k < frames && source.next(gray) == FrameSource::Status::Frame; ++k) {
    seq.frames.push_back(gray(cv::Rect(0, 0, width, gray.rows)).clone());
    seq.truth.push_back(gt.at(static_cast<std::size_t>(k)).corners);
  }
  return seq;
}

struct BorderRun {
  double mean = 0, worst = 0;
  int silent = 0, lost = 0, frames = 0;
};

BorderRun trackCropped(FrameTracker& t, const CroppedSequence& seq) {
  t.initialize(seq.frames.front(), seq.truth.front());
  BorderRun r;
  for (std::size_t k = 1; k < seq.frames.size(); ++k) {
    const TrackStep s = t.track(seq.frames[k]);
    const double e = cornerError(s.corners, seq.truth[k]);
    r.mean += e;
    r.worst = std::max(r.worst, e);
    r.silent += s.ok() && e > 5.0;
    r.lost += !s.ok();
    ++r.frames;
  }
  r.mean /= std::max(1, r.frames);
  return r;
}

TEST(BorderTemplate, ShareInsideIsMeasuredOnTheQuadrilateral) {
  const Corners q = {Eigen::Vector2d(-50, 100), Eigen::Vector2d(150, 100), Eigen::Vector2d(150, 300),
                     Eigen::Vector2d(-50, 300)};
  EXPECT_NEAR(insideShare(q, 640, 480), 0.75, 0.02);  // 150.5 of its 200 px
  EXPECT_NO_THROW(checkInitialCorners(q, 640, 480));
  Corners far = q;
  for (Eigen::Vector2d& c : far) c.x() -= 120;  // 30 of 200 px inside (5 of the 32 columns sampled)
  const std::string e = errorOf<std::invalid_argument>([&] { checkInitialCorners(far, 640, 480); });
  EXPECT_NE(e.find("less than half of the template lies inside the 640 x 480 image (16 %)"), std::string::npos) << e;
}

// The template crosses the right border by 40 px of its 277 on frame 0.
TEST(BorderTemplate, CroppedSlowSequenceTracksAgainstGroundTruth) {
  const int width = 450;
  const CroppedSequence seq = croppedSlow(width, testing::sanitized() ? 12 : 60);
  ASSERT_GE(seq.frames.size(), 12u);
  ASSERT_GT(seq.truth.front()[2].x(), width + 35);
  TrackerLearnOptions learn;
  learn.threads = 2;
  HyperplaneTracker t(learn);
  const BorderRun r = trackCropped(t, seq);
  // Every sample of the model lies on the first frame.
  for (const Eigen::Vector2d& p : t.model().points) {
    const Eigen::Vector2d x = applyHomography(t.warp().fromCorners(seq.truth.front()).H, p);
    EXPECT_LE(x.x(), width - 2.0);
  }
  EXPECT_LT(t.model().points.size(), 400u);
  EXPECT_GT(t.model().points.size(), 280u);
  std::printf("border template (slow, %d px wide, %zu samples): mean %.3f px, worst %.3f px, lost %d of %d\n", width,
              t.model().points.size(), r.mean, r.worst, r.lost, r.frames);
  EXPECT_EQ(r.silent, 0);
  EXPECT_EQ(r.lost, 0);
  EXPECT_LT(r.mean, 0.15);
  EXPECT_LT(r.worst, 0.5);
}

TEST(BorderTemplate, EccTracksItAndLucasKanadeSaysWhyNot) {
  const CroppedSequence seq = croppedSlow(450, testing::sanitized() ? 6 : 20);
  EccTracker ecc;
  const BorderRun r = trackCropped(ecc, seq);
  std::printf("border template, ecc: mean %.3f px, worst %.3f px, lost %d of %d\n", r.mean, r.worst, r.lost, r.frames);
  EXPECT_EQ(r.silent, 0);
  EXPECT_EQ(r.lost, 0);
  EXPECT_LT(r.mean, 0.3);
  LucasKanadeTracker lk;
  const std::string e = errorOf<std::invalid_argument>([&] { lk.initialize(seq.frames.front(), seq.truth.front()); });
  EXPECT_NE(e.find("crosses the image border"), std::string::npos) << e;
  // --refine needs every template pixel as well.
  TrackOptions refine;
  refine.refine = true;
  TrackerLearnOptions learn;
  learn.threads = 2;
  HyperplaneTracker t(learn, refine);
  const std::string r2 = errorOf<std::invalid_argument>([&] { t.initialize(seq.frames.front(), seq.truth.front()); });
  EXPECT_NE(r2.find("TrackOptions::refine needs the whole template"), std::string::npos) << r2;
}

// A template that exactly touches the border: the learning perturbations
// that would push samples out of the frame are redrawn, so none is learned
// from the fill value outside; the track is as precise as inside.
TEST(BorderTemplate, TouchingTheBorderLearnsNoSampleOutside) {
  const Corners q = {Eigen::Vector2d(0, 140), Eigen::Vector2d(200, 140), Eigen::Vector2d(200, 340),
                     Eigen::Vector2d(0, 340)};
  const cv::Mat f0 = texturedFrame(q);
  TrackerLearnOptions learn;
  learn.threads = 2;
  HyperplaneTracker t(learn);
  t.initialize(f0, q);
  // A move of 3 px right and down: recovered from the touching start.
  Corners moved = q;
  for (Eigen::Vector2d& c : moved) c += Eigen::Vector2d(3, 2);
  const TrackStep s = t.track(texturedFrame(moved));
  EXPECT_TRUE(s.ok()) << s.reason;
  EXPECT_LT(cornerError(s.corners, moved), 0.1);
  // ...and 3 px back left, part of it now outside the frame.
  Corners left = q;
  for (Eigen::Vector2d& c : left) c += Eigen::Vector2d(-3, 1);
  const TrackStep b = t.track(texturedFrame(left));
  EXPECT_TRUE(b.ok()) << b.reason;
  EXPECT_LT(cornerError(b.corners, left), 0.1);
}

}  // namespace
}  // namespace invjac
