// The ViSP adapters: the template trackers reproduce corners through their
// warp parametrisation and align, vpServo's point laws give invjac's IBVS
// twists, and ViSP's photometric law converges from a small displacement.
#include <gtest/gtest.h>

#include <cstdlib>

#include "invjac/io/frame_source.hpp"
#include "invjac/scene/sequence.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/point_laws.hpp"
#include "invjac/servo/scenario.hpp"
#include "invjac/track/run.hpp"
#include "visp_servo.hpp"
#include "visp_tracker.hpp"

using namespace invjac;

namespace {

const std::string kSlow = std::string(INVJAC_SOURCE_DIR) + "/datasets/slow";
bool sanitized() { return std::getenv("INVJAC_SANITIZED") != nullptr; }

Corners shifted(const Corners& q, const Eigen::Vector2d& d) {
  Corners out = q;
  for (auto& c : out) c += d;
  return out;
}

Observation observe(const PlanarTarget& target, const PinholeCamera& camera, const Pose& cMo) {
  Observation obs;
  const auto X = target.corners();
  for (std::size_t k = 0; k < 4; ++k) {
    const Eigen::Vector3d Xc = cMo * X[k];
    obs.corners_px[k] = camera.project(Xc);
    obs.depths[k] = Xc.z();
  }
  return obs;
}

}  // namespace

TEST(VispTracker, AlignsFromShiftedCornersOnTheTemplateFrame) {
  const SequenceReader seq(kSlow);
  const cv::Mat frame = seq.frame(0);
  const Corners truth = seq.groundTruth().at(0);
  for (VispTrackerKind kind : allVispTrackerKinds()) {
    VispTemplateTracker t(kind);
    t.initialize(frame, truth);
    int iterations = 0;
    const Corners result = t.alignCorners(frame, shifted(truth, Eigen::Vector2d(4.0, -3.0)), &iterations);
    EXPECT_LT(cornerError(result, truth), 0.5) << toString(kind);
    EXPECT_GT(iterations, 0) << toString(kind);
  }
}

TEST(VispTracker, RebuildAfterADivergedAlignmentMatchesAFreshTracker) {
  const SequenceReader seq(kSlow);
  const cv::Mat frame = seq.frame(0);
  const Corners truth = seq.groundTruth().at(0);
  const Corners start = shifted(truth, Eigen::Vector2d(6.0, 5.0));
  VispTemplateTracker fresh(VispTrackerKind::SsdInverseCompositional);
  fresh.initialize(frame, truth);
  const Corners expected = fresh.alignCorners(frame, start);
  ASSERT_LT(cornerError(expected, truth), 0.5);

  VispTemplateTracker used(VispTrackerKind::SsdInverseCompositional);
  used.initialize(frame, truth);
  // A start far outside the basin: ViSP diverges (or throws).
  Corners wild = truth;
  wild[0] += Eigen::Vector2d(-90, -70), wild[1] += Eigen::Vector2d(80, -95);
  wild[2] += Eigen::Vector2d(95, 85), wild[3] += Eigen::Vector2d(-85, 90);
  try {
    used.alignCorners(frame, wild);
  } catch (const std::exception&) {
  }
  used.rebuild();
  EXPECT_LT(cornerError(used.alignCorners(frame, start), expected), 1e-6);
}

TEST(VispTracker, TracksTheSlowSequenceCloseToTheGroundTruth) {
  const std::vector<TrackRow> gt = readCornerTrack(kSlow + "/groundtruth.csv");
  for (VispTrackerKind kind : {VispTrackerKind::SsdInverseCompositional, VispTrackerKind::ZnccInverseCompositional}) {
    FrameSource source(kSlow);
    VispTemplateTracker t(kind);
    TrackRunOptions o;
    o.progress = false;
    o.max_frames = sanitized() ? 4 : 15;
    const TrackSummary s = runTracking(source, t, gt.front().corners, &gt, o);
    EXPECT_EQ(s.lost_frames, 0) << toString(kind);
    EXPECT_LT(s.corner_error_mean_px, 1.0) << toString(kind);
  }
}

TEST(VispTracker, RejectsUnusableCorners) {
  const SequenceReader seq(kSlow);
  VispTemplateTracker t(VispTrackerKind::SsdInverseCompositional);
  const Corners collinear = {Eigen::Vector2d(10, 10), Eigen::Vector2d(50, 10), Eigen::Vector2d(90, 10),
                          Eigen::Vector2d(130, 10)};
  EXPECT_THROW(t.initialize(seq.frame(0), collinear), std::invalid_argument);
  EXPECT_THROW(t.alignCorners(seq.frame(0), collinear), std::logic_error);  // never initialised
}

TEST(VispServo, PointLawsGiveInvjacIbvsTwists) {
  const Scenario sc = paperScenario("paper-complex");
  const ServoContext ctx = sc.context();
  const Pose cMo = sc.initialCMo();
  const Observation obs = observe(*sc.target, sc.camera, cMo);
  const std::pair<VispServoKind, IbvsLaw::Matrix> pairs[] = {{VispServoKind::Current, IbvsLaw::Matrix::Current},
                                                            {VispServoKind::Desired, IbvsLaw::Matrix::Desired},
                                                            {VispServoKind::Mean, IbvsLaw::Matrix::Mean}};
  for (const auto& [vk, ik] : pairs) {
    std::unique_ptr<ServoLaw> visp = makeVispLaw(vk, ctx);
    IbvsLaw ours(ctx, ik);
    const Vector6d a = visp->control(visp->features(obs), obs);
    const Vector6d b = ours.control(ours.features(obs), obs);
    EXPECT_GT(b.norm(), 1e-3);
    EXPECT_LT((a - b).norm(), 1e-9 * (1 + b.norm())) << toString(vk) << "\n" << a.transpose() << "\n" << b.transpose();
    // The clone builds its own task and gives the same twist.
    std::unique_ptr<ServoLaw> copy = visp->clone();
    EXPECT_LT((copy->control(copy->features(obs), obs) - a).norm(), 1e-12);
  }
}

TEST(VispServo, PhotometricLawConvergesFromASmallDisplacement) {
  Scenario sc;
  sc.camera = PinholeCamera(870, 870, 160, 120, 320, 240);
  sc.target = std::make_shared<PlanarTarget>(PlanarTarget::builtin(0.6, 0.43));
  sc.desired_cMo = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1.0));
  const ServoContext ctx = sc.context();
  std::unique_ptr<ServoLaw> law = makeVispLaw(VispServoKind::Luminance, ctx);
  const Pose start = applyTwist(sc.desired_cMo, (Vector6d() << 0.01, -0.01, 0.02, 0.02, 0.01, 0.03).finished());
  ServoOptions o;
  o.max_iterations = sanitized() ? 60 : 200;
  const ServoResult r = runServo(*law, sc.camera, *sc.target, sc.desired_cMo, start, o);
  EXPECT_TRUE(r.converged()) << toString(r.stop_reason) << " t " << r.final_translation_error_m << " r "
                           << r.final_rotation_error_deg;
  // At the goal the error image is zero and so is the twist.
  const ViewRenderer renderer(sc.camera, *sc.target, servoRenderOptions());
  Observation at_goal = observe(*sc.target, sc.camera, sc.desired_cMo);
  at_goal.view = renderer.renderFloat(sc.desired_cMo);
  std::unique_ptr<ServoLaw> fresh = law->clone();
  EXPECT_LT(fresh->control(fresh->features(at_goal), at_goal).norm(), 1e-9);
}
