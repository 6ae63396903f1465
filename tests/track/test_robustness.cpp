// Bad inputs give clear errors, never crashes; a target that leaves the view
// is reported lost; baselines and refinement behave.
#include <gtest/gtest.h>

#include <cstdio>

#include "invjac/core/angles.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/scene/dataset.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/features.hpp"
#include "invjac/track/homography.hpp"
#include "invjac/track/photometric.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/tracker.hpp"
#include "synthetic.hpp"
#include "../common/errors.hpp"
#include "../common/temp_dir.hpp"
#include "track/sampling.hpp"


namespace invjac {
namespace {

using testing::contains;
using testing::errorOf;

TrackerLearnOptions small() {
  TrackerLearnOptions c;
  c.threads = 2;
  return c;
}

TEST(BadInput, CornersOutsideTheImageOrCollinear) {
  const cv::Mat frame = texturedFrame(exampleQuad());
  HyperplaneTracker t(small());
  // A template may cross the border, but not lie mostly outside it.
  Corners outside = exampleQuad();
  for (Eigen::Vector2d& c : outside) c.x() += 330;  // 90 of its 200 px inside
  EXPECT_NE(errorOf<std::invalid_argument>([&] { t.initialize(frame, outside); }).find("less than half of the template"),
            std::string::npos);
  const Corners line = {Eigen::Vector2d(100, 100), Eigen::Vector2d(200, 100), Eigen::Vector2d(300, 100), Eigen::Vector2d(100, 300)};
  EXPECT_NE(errorOf<std::invalid_argument>([&] { t.initialize(frame, line); }).find("collinear"), std::string::npos);
  EXPECT_NE(errorOf<std::invalid_argument>([&] { t.initialize(cv::Mat(), exampleQuad()); }).find("gray"),
            std::string::npos);
  TrackerLearnOptions bad = small();
  bad.ranges = {0.3, 1.5};
  EXPECT_THROW(HyperplaneTracker b(bad), std::invalid_argument);
  TrackerLearnOptions pose = small();
  pose.warp = WarpType::Pose;
  EXPECT_NE(errorOf<std::invalid_argument>([&] { HyperplaneTracker p(pose); }).find("target size"), std::string::npos);
}

TEST(BadInput, TexturelessTemplateIsRefused) {
  const cv::Mat flat(480, 640, CV_8UC1, cv::Scalar(128));
  HyperplaneTracker t(small());
  EXPECT_NE(errorOf<std::runtime_error>([&] { t.initialize(flat, exampleQuad()); }).find("textureless"),
            std::string::npos);
  // A single vertical edge: intensities change only along x, so most corner
  // motions leave the template unchanged. The template check refuses it
  // before learning; without that check learning's own rank test does
  // (dX cannot tell those motions apart).
  cv::Mat edge(480, 640, CV_8UC1, cv::Scalar(60));
  edge.colRange(320, 640).setTo(200);
  TrackerLearnOptions raw = small();
  raw.normalize = false;
  HyperplaneTracker checked(raw);
  const std::string first = errorOf<std::invalid_argument>([&] { checked.initialize(edge, exampleQuad()); });
  EXPECT_NE(first.find("does not fix its corners"), std::string::npos) << first;
  TrackOptions unchecked;
  unchecked.min_template_constraint = 0;
  HyperplaneTracker e(raw, unchecked);
  const std::string msg = errorOf<std::runtime_error>([&] { e.initialize(edge, exampleQuad()); });
  EXPECT_NE(msg.find("not observable"), std::string::npos) << msg;
}

TEST(Loss, TargetLeavingTheViewIsReportedLost) {
  const testing::TempDir tmp("track_leave");
  const testing::LeaveViewSequence seq = testing::writeLeaveViewSequence(tmp.str());
  const DatasetSummary& made = seq.made;
  const std::vector<TrackRow>& gt = seq.ground_truth;
  ASSERT_GT(made.frames_outside, 0);

  FrameSource src(tmp.str());
  HyperplaneTracker tracker(small());
  TrackRunOptions ro;
  ro.progress = false;
  std::vector<TrackRow> rows;
  const TrackSummary s = runTracking(src, tracker, gt.front().corners, &gt, ro, &rows);
  ASSERT_EQ(s.frames, made.frames);
  EXPECT_GT(s.lost_frames, 0);
  EXPECT_GE(s.first_lost_frame, 1);
  // Every frame whose target is entirely outside the image is lost.
  const PinholeCamera cam(500, 500, 319.5, 239.5, 640, 480);
  int outside = 0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    bool any_in = false;
    for (const auto& c : gt[i].corners) any_in = any_in || cam.contains(c);
    // Corners all outside does not mean the target is: require a margin.
    bool all_far = true;
    for (const auto& c : gt[i].corners) all_far = all_far && (c.x() < -50 || c.x() > 690 || c.y() < -50 || c.y() > 530);
    if (!any_in && all_far) {
      ++outside;
      EXPECT_FALSE(rows[i].ok) << "frame " << i;
    }
  }
  EXPECT_GT(outside, 0);
  // While the target is fully inside, the first frames are tracked.
  EXPECT_TRUE(rows[1].ok);
}

TEST(Baselines, EccAndLucasKanadeRecoverAKnownDisplacement) {
  const Corners q0 = exampleQuad();
  Eigen::Matrix<double, 8, 1> d;
  d << 6, 4, 5, 3, 7, 5, 6, 2;
  const Corners truth = testing::offsetQuad(q0, d);
  const cv::Mat f0 = texturedFrame(q0), f1 = texturedFrame(truth);
  EccTracker ecc;
  ecc.initialize(f0, q0);
  const TrackStep e = ecc.track(f1);
  EXPECT_TRUE(e.ok()) << e.reason;
  EXPECT_LT(cornerError(e.corners, truth), 0.2);
  LucasKanadeTracker lk;
  lk.initialize(f0, q0);
  const TrackStep l = lk.track(f1);
  EXPECT_TRUE(l.ok()) << l.reason;
  EXPECT_LT(cornerError(l.corners, truth), 0.2);
}

TEST(Refinement, CeresRefinementTightensTheCascade) {
  const Corners q0 = exampleQuad();
  Eigen::Matrix<double, 8, 1> d;
  d << 11, -7, 9, -4, 12, -6, 10, -8;
  const Corners truth = testing::offsetQuad(q0, d);
  const cv::Mat f0 = texturedFrame(q0), f1 = texturedFrame(truth);
  HyperplaneTracker plain(small());
  plain.initialize(f0, q0);
  TrackOptions ro;
  ro.refine = true;
  HyperplaneTracker refined(small(), ro);
  refined.initialize(f0, q0);
  const double e_plain = cornerError(plain.track(f1).corners, truth);
  const double e_refined = cornerError(refined.track(f1).corners, truth);
  EXPECT_LT(e_refined, 0.05);
  EXPECT_LT(e_refined, e_plain);
}

// A striped bar over a quarter of the target: least squares is dragged off
// by it, the robust (Tukey) refinement is not.
TEST(Refinement, RobustRefinementIgnoresAnOccluder) {
  const Corners q0 = exampleQuad();
  const Corners ref = rectangleQuad(200, 200);
  const cv::Mat tmpl = rectifyTemplate(texturedFrame(q0), homographyFromQuads(ref, q0), 200, 200);
  Eigen::Matrix<double, 8, 1> d;
  d << 3, -2, 2, -1, 3, -2, 2, -3;
  const Corners truth = testing::offsetQuad(q0, d);
  cv::Mat f1 = texturedFrame(truth);
  for (int y = 250; y < 350; ++y)
    for (int x = 200; x < 330; ++x) f1.at<unsigned char>(y, x) = ((x / 4) % 2) ? 250 : 20;
  // Start 1 px off the truth in every corner coordinate.
  const Corners start = testing::offsetQuad(truth, Eigen::Matrix<double, 8, 1>::Constant(1.0));
  const Eigen::Matrix3d H = homographyFromQuads(ref, start);
  PhotometricOptions o;
  const double e_plain = cornerError(applyHomography(PhotometricAligner(tmpl, o).align(f1, H), ref), truth);
  o.robust = true;
  const double e_robust = cornerError(applyHomography(PhotometricAligner(tmpl, o).align(f1, H), ref), truth);
  std::printf("occluded refinement: least squares %.3f px, robust %.3f px\n", e_plain, e_robust);
  // Measured: 0.886 px for least squares, 0.028 px robust (0.021 px robust
  // without the occluder).
  EXPECT_LT(e_robust, 0.06);
  EXPECT_GT(e_plain, 5 * e_robust);
}

TEST(PoseWarpTracking, OnePassRecoversAPoseOffsetOnARenderedView) {
  const PinholeCamera cam(500, 500, 319.5, 239.5, 640, 480);
  const PlanarTarget target = PlanarTarget::builtin(1.0, 1.0);
  const ViewRenderer renderer(cam, target);
  const Pose c0 = Pose::fromThetaU(Eigen::Vector3d(0.05, -0.03, 2.2), Eigen::Vector3d(0.15, -0.1, 0.05));
  const Corners q0 = projectCorners(cam, target, c0);
  TrackerLearnOptions c = small();
  c.warp = WarpType::Pose;
  c.camera = cam;
  c.target_width_m = 1.0;
  c.target_height_m = 1.0;
  HyperplaneTracker t(c);
  t.initialize(renderer.render(c0), q0);
  Vector6d xi;
  xi << 0.03, -0.02, 0.05, 0.01, -0.015, 0.04;  // a few pixels to ~10 px of corner motion
  const Pose c1 = applyTwist(c0, xi);
  const Corners truth = projectCorners(cam, target, c1);
  ASSERT_GT(cornerError(q0, truth), 4.0);
  const TrackStep s = t.track(renderer.render(c1));
  EXPECT_TRUE(s.ok()) << s.reason;
  EXPECT_LT(cornerError(s.corners, truth), 1.0);
  // Depth is the least observable direction: 4 cm is under 2 % of it.
  EXPECT_LT(poseError(t.state().cMo, c1).translation_m, 0.04);
}

// The pose correction holds away from the pose J⊕ was learned at: a model
// learned on a fronto-parallel view aligns a view tilted by 40° (measured:
// 0.07 px from 16 px). This is why the offset is removed as a homography of
// the template: a rigid offset carried in the target frame does not hold
// here, since a tilt seen from another tilt does not look the same.
TEST(PoseWarpTracking, AlignsAtATiltFarFromTheLearnedOne) {
  const PinholeCamera cam(500, 500, 319.5, 239.5, 640, 480);
  const PlanarTarget target = PlanarTarget::builtin(1.0, 1.0);
  const ViewRenderer renderer(cam, target);
  const Pose c0 = Pose::fromThetaU(Eigen::Vector3d(0, 0, 2.4), Eigen::Vector3d(0, 0, 0));
  const Pose c1 = Pose::fromThetaU(Eigen::Vector3d(0.05, 0, 2.4), Eigen::Vector3d(0, 40 * kDegree, 0.1));
  TrackerLearnOptions c = small();
  c.warp = WarpType::Pose;
  c.camera = cam;
  c.target_width_m = 1.0;
  c.target_height_m = 1.0;
  HyperplaneTracker t(learnTrackerModel(renderer.render(c0), projectCorners(cam, target, c0), c));
  const cv::Mat f1 = renderer.render(c1);
  const Corners truth = projectCorners(cam, target, c1);
  t.initialize(f1, truth);
  Vector6d xi;
  xi << 0.03, -0.02, 0.04, 0.02, -0.02, 0.03;
  const WarpState start = t.warp().fromCorners(projectCorners(cam, target, applyTwist(c1, xi)));
  ASSERT_GT(cornerError(t.warp().imageCorners(start), truth), 4.0);
  const WarpState s = t.align(f1, start).state;
  std::printf("pose warp at a 40 deg tilt: %.3f px from %.1f px\n", cornerError(t.warp().imageCorners(s), truth),
              cornerError(t.warp().imageCorners(start), truth));
  EXPECT_LT(cornerError(t.warp().imageCorners(s), truth), 0.5);
}

// The pose warp recovers with image shifts too: the target comes back from
// a blank stretch half its size to the right, beyond the coarsest
// level's reach from the last good estimate, but next to one of the shifts.
TEST(PoseWarpTracking, RecoversAJumpThroughShiftedStarts) {
  const PinholeCamera cam(500, 500, 319.5, 239.5, 640, 480);
  const PlanarTarget target = PlanarTarget::builtin(1.0, 1.0);
  const ViewRenderer renderer(cam, target);
  const Pose c0 = Pose::fromThetaU(Eigen::Vector3d(-0.2, 0.0, 2.6), Eigen::Vector3d(0.1, -0.05, 0.02));
  const Corners q0 = projectCorners(cam, target, c0);
  const double side = 0.5 * ((q0[1] - q0[0]).norm() + (q0[2] - q0[3]).norm());
  // Half the size in x at the target's depth.
  const Pose c1 = Pose::fromThetaU(c0.translation() + Eigen::Vector3d(0.5 * side * c0.translation().z() / 500, 0, 0),
                                   Eigen::Vector3d(0.1, -0.05, 0.02));
  const Corners truth = projectCorners(cam, target, c1);
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  TrackerLearnOptions c = small();
  c.warp = WarpType::Pose;
  c.camera = cam;
  c.target_width_m = 1.0;
  c.target_height_m = 1.0;
  const cv::Mat f0 = renderer.render(c0);
  const TrackerModel model = learnTrackerModel(f0, q0, c);  // learned once, for both trackers
  auto firstBack = [&](int shifts) {
    TrackOptions o;
    o.recovery_shifts = shifts;
    o.redetect = false;  // the shifts alone
    HyperplaneTracker t(model, o);
    t.initialize(f0, q0);
    EXPECT_FALSE(t.track(blank).ok());
    return t.track(renderer.render(c1));
  };
  // Found on the first frame back (ok once the next frame confirms it).
  const TrackStep with = firstBack(8);
  EXPECT_EQ(with.loss, LossReason::Unconfirmed) << with.reason;
  EXPECT_LT(cornerError(with.corners, truth), 1.0);
  const TrackStep without = firstBack(0);
  EXPECT_FALSE(cornerError(without.corners, truth) < 1.0);
}

}  // namespace
}  // namespace invjac
