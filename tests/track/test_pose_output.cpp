// Pose output of a corner track (pose from the corners, pose columns of the
// track file) against the ground-truth poses of rendered sequences, and the
// silent-failure count of the tracking loop.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "invjac/core/angles.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/scene/sequence.hpp"
#include "invjac/track/pose_from_corners.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/tracker.hpp"
#include "../common/datasets.hpp"
#include "../common/temp_dir.hpp"

namespace invjac {
namespace {

// Exact corners of a rendered sequence give back its poses: IPPE + LM is
// exact up to rounding, and the previous pose keeps the mirror solution out.
TEST(PoseFromCorners, RecoversTheGroundTruthPosesFromExactCorners) {
  const SequenceReader seq(testing::datasetDir("very-fast").string());
  ASSERT_TRUE(seq.hasPoses());
  const CornerPoseEstimator est(seq.camera(), seq.target().widthMetres(), seq.target().heightMetres());
  std::optional<Pose> previous;
  double worst_t = 0, worst_r = 0;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const auto p = est.estimate(seq.groundTruth()[i], previous ? &*previous : nullptr);
    ASSERT_TRUE(p) << "frame " << i;
    const PoseError e = poseError(p->cMo, seq.poses()[i]);
    worst_t = std::max(worst_t, e.translation_m);
    worst_r = std::max(worst_r, e.rotation_rad);
    EXPECT_LT(p->reprojection_px, 1e-6) << "frame " << i;
    previous = p->cMo;
  }
  EXPECT_LT(worst_t, 1e-6);
  EXPECT_LT(worst_r, 1e-6);
}

TEST(PoseFromCorners, RefusesCornersWithoutAPose) {
  const CornerPoseEstimator est(PinholeCamera{}, 1.0, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Corners c{Eigen::Vector2d(nan, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(1, 1), Eigen::Vector2d(0, 1)};
  EXPECT_FALSE(est.estimate(c));
  c = {Eigen::Vector2d(10, 10), Eigen::Vector2d(10, 10), Eigen::Vector2d(10, 10), Eigen::Vector2d(10, 10)};
  EXPECT_FALSE(est.estimate(c));
  EXPECT_THROW(CornerPoseEstimator(PinholeCamera{}, 0.0, 1.0), std::invalid_argument);
}

// Exact corners of a ray-cast (held-out) sequence give back its poses too:
// the second renderer's ground truth is consistent with the first's conventions.
TEST(PoseFromCorners, RecoversTheRayCastPoses) {
  const SequenceReader seq(testing::datasetDir("heldout/klimt-blur").string());
  const CornerPoseEstimator est(seq.camera(), seq.target().widthMetres(), seq.target().heightMetres());
  std::optional<Pose> previous;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const auto p = est.estimate(seq.groundTruth()[i], previous ? &*previous : nullptr);
    ASSERT_TRUE(p) << "frame " << i;
    const PoseError e = poseError(p->cMo, seq.poses()[i]);
    EXPECT_LT(e.translation_m, 1e-6) << "frame " << i;
    EXPECT_LT(e.rotation_rad, 1e-6) << "frame " << i;
    previous = p->cMo;
  }
}

// Tracked corners, through the tracking loop: the pose of every frame
// against poses.csv, read back from the track file. Thresholds from
// measurement (30 frames of datasets/fast: mean translation error 0.0004 of
// the depth, rotation 0.023 deg mean, 0.067 deg worst), with a margin of 3-5.
TEST(PoseFromCorners, TrackedPosesFollowTheGroundTruthThroughTheTrackFile) {
  const std::string dir = testing::datasetDir("fast").string();
  const SequenceReader seq(dir);
  const CornerPoseEstimator est(seq.camera(), seq.target().widthMetres(), seq.target().heightMetres());
  const testing::TempDir tmp("pose_track");
  TrackerLearnOptions learn;
  learn.threads = 2;
  HyperplaneTracker tracker(learn);
  FrameSource source(dir);
  TrackRunOptions ro;
  ro.progress = false;
  ro.max_frames = 30;
  ro.output = tmp / "track.csv";
  ro.pose = &est;
  const auto gt = readCornerTrack(dir + "/groundtruth.csv");
  const TrackSummary s = runTracking(source, tracker, gt.front().corners, &gt, ro);
  ASSERT_EQ(s.frames, 30);
  const auto rows = readCornerTrack(ro.output);
  ASSERT_EQ(rows.size(), 30u);
  double sum_t = 0, sum_r = 0, worst_r = 0;
  for (const TrackRow& r : rows) {
    ASSERT_TRUE(r.cMo) << "frame " << r.frame;
    const Pose& truth = seq.poses()[static_cast<std::size_t>(r.frame)];
    const PoseError e = poseError(*r.cMo, truth);
    sum_t += e.translation_m / truth.translation().z();
    sum_r += e.rotation_rad;
    worst_r = std::max(worst_r, e.rotation_rad);
    EXPECT_LT(r.reprojection_px, 0.5) << "frame " << r.frame;  // 4 corners, 6 DOF: nearly exact
  }
  std::printf("tracked poses: mean translation error %.5f of the depth, mean rotation %.4f deg, worst %.4f deg\n",
              sum_t / 30, sum_r / 30 / kDegree, worst_r / kDegree);
  // comparePoses (invjac-track's pose error) sums the same errors.
  const PoseTrackError pe = comparePoses(rows, seq.poses());
  EXPECT_EQ(pe.compared, 30);
  EXPECT_EQ(pe.without_pose, 0);
  EXPECT_NEAR(pe.rotation_mean_deg, sum_r / 30 / kDegree, 1e-9);
  EXPECT_NEAR(pe.rotation_max_deg, worst_r / kDegree, 1e-9);
  EXPECT_LT(sum_t / 30, 0.002) << "mean translation error relative to depth";
  EXPECT_LT(sum_r / 30, 0.1 * kDegree) << "mean rotation error";
  EXPECT_LT(worst_r, 0.3 * kDegree);
}

TEST(TrackFile, PoseColumnsRoundTripAndEmptyPosesStayEmpty) {
  const testing::TempDir tmp("pose_csv");
  std::vector<TrackRow> rows(2);
  rows[0].corners = {Eigen::Vector2d(1, 2), Eigen::Vector2d(30, 2), Eigen::Vector2d(30, 40), Eigen::Vector2d(1, 40)};
  rows[1] = rows[0];
  rows[1].frame = 1;
  rows[1].ok = false;
  rows[0].cMo = Pose::fromThetaU({0.1, -0.2, 2.5}, {0.01, 0.2, -0.3});
  rows[0].reprojection_px = 0.25;
  const std::string text = formatTrackCsv(rows);
  EXPECT_EQ(text.substr(0, text.find('\n')), "frame,x0,y0,x1,y1,x2,y2,x3,y3,status,tx,ty,tz,ux,uy,uz,reprojection_px");
  writeTrackCsv(tmp / "t.csv", rows);
  const auto back = readCornerTrack(tmp / "t.csv");
  ASSERT_EQ(back.size(), 2u);
  ASSERT_TRUE(back[0].cMo);
  EXPECT_LT((back[0].cMo->translation() - rows[0].cMo->translation()).norm(), 1e-12);
  EXPECT_LT((back[0].cMo->thetaU() - rows[0].cMo->thetaU()).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(back[0].reprojection_px, 0.25);
  EXPECT_FALSE(back[1].cMo);
  // Without poses the file keeps the ten columns scripts rely on.
  rows[0].cMo.reset();
  const std::string plain = formatTrackCsv(rows);
  EXPECT_EQ(plain.substr(0, plain.find('\n')), "frame,x0,y0,x1,y1,x2,y2,x3,y3,status");
}

// A tracker that reports every frame ok but puts the corners off by a known
// amount on some of them, and loses one.
class ScriptedTracker : public FrameTracker {
 public:
  explicit ScriptedTracker(std::vector<TrackRow> truth) : truth_(std::move(truth)) {}
  std::string method() const override { return "scripted"; }
  void initialize(const cv::Mat&, const Corners&) override {}
  double initializeMs() const override { return 0; }
  TrackStep track(const cv::Mat&) override {
    ++frame_;
    TrackStep s;
    s.corners = truth_[static_cast<std::size_t>(frame_)].corners;
    const double off = frame_ == 3 ? 5.5 : frame_ == 4 ? 4.5 : frame_ == 6 ? 40 : 0;
    for (auto& c : s.corners) c.x() += off;
    if (frame_ == 6) s.loss = LossReason::LowCorrelation;  // 40 px off but reported lost: not silent
    return s;
  }

 private:
  std::vector<TrackRow> truth_;
  int frame_ = 0;
};

TEST(TrackRun, CountsFramesReportedOkWhileFarFromTheTruthAsSilentFailures) {
  const std::string dir = testing::datasetDir("slow").string();
  const auto gt = readCornerTrack(dir + "/groundtruth.csv");
  ScriptedTracker tracker(gt);
  FrameSource source(dir);
  TrackRunOptions ro;
  ro.progress = false;
  ro.max_frames = 8;
  const TrackSummary s = runTracking(source, tracker, gt.front().corners, &gt, ro);
  EXPECT_EQ(s.silent_failures, 1);  // frame 3 (5.5 px); frame 4 is within 5 px, frame 6 is lost
  EXPECT_EQ(s.lost_frames, 1);
  EXPECT_NEAR(s.corner_error_max_px, 40, 1e-9);
  // A reference that lost a frame cannot call it a failure.
  auto ref = gt;
  ref[3].ok = false;
  ScriptedTracker again(gt);
  FrameSource source2(dir);
  EXPECT_EQ(runTracking(source2, again, gt.front().corners, &ref, ro).silent_failures, 0);
}

}  // namespace
}  // namespace invjac
