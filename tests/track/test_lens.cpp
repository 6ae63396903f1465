// Tracking through a lens: frames rendered with the distortion of a real
// calibration (calibrateCamera on OpenCV's chessboards, scaled to 320 x 240),
// tracked with that calibration as a cv::FileStorage file. The pose from the
// corners and the pose warp must find the rendered poses; the same frames
// with the lens ignored must not.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "../common/temp_dir.hpp"
#include "invjac/core/angles.hpp"
#include "invjac/geometry/calibration_io.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/track/overlay.hpp"
#include "invjac/track/track_setup.hpp"

namespace invjac {
namespace {

struct LensSequence {
  CalibratedCamera camera;
  PlanarTarget target = PlanarTarget::builtin(0.2, 0.15);
  std::vector<Pose> poses;
  std::vector<cv::Mat> frames;
  std::vector<Corners> corners;  // observed (distorted) pixels
};

// The target off the image centre, where this lens moves it by about 6 px,
// drifting and turning a little from frame to frame.
LensSequence render(int frames) {
  LensSequence s;
  const CalibratedCamera full = loadCalibration(std::string(INVJAC_SOURCE_DIR) + "/tests/geometry/data/left_calibration.yml");
  const PinholeCamera& f = full.pinhole;
  s.camera = CalibratedCamera(PinholeCamera(f.fx / 2, f.fy / 2, (f.cx + 0.5) / 2 - 0.5, (f.cy + 0.5) / 2 - 0.5, 320, 240),
                              full.lens);
  const ViewRenderer renderer(s.camera.pinhole, s.target);
  // Each observed pixel shows what the pinhole camera sees at its ideal position.
  std::vector<Eigen::Vector2d> ideal;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) ideal.push_back(s.camera.undistort(Eigen::Vector2d(x, y)).value_or(Eigen::Vector2d(-1e6, -1e6)));
  for (int k = 0; k < frames; ++k) {
    const Pose cMo = Pose::fromThetaU(Eigen::Vector3d(0.11 - 0.004 * k, -0.045 + 0.002 * k, 0.55 + 0.004 * k),
                                      Eigen::Vector3d(0.15 + 0.01 * k, -0.1, 0.05 - 0.01 * k));
    Eigen::VectorXf v;
    renderer.sample(cMo, ideal, v, 90.0f);
    cv::Mat frame(240, 320, CV_8U);
    for (int i = 0; i < v.size(); ++i) frame.data[i] = cv::saturate_cast<uchar>(v[i]);
    s.poses.push_back(cMo);
    s.frames.push_back(frame);
    s.corners.push_back(s.camera.distort(projectCorners(s.camera.pinhole, s.target, cMo)));
  }
  return s;
}

struct Errors {
  double corner_px = 0, translation_m = 0, rotation_deg = 0;
};

// The worst errors of a track of the sequence.
Errors trackOf(const LensSequence& s, TrackRequest r) {
  r.learn.points = 200;
  r.learn.threads = 2;
  r.corners = s.corners[0];
  r.target_size = std::array<double, 2>{s.target.widthMetres(), s.target.heightMetres()};
  TrackSession session(TrackSetup(r, "", s.frames[0].size()));
  session.initialize(s.frames[0], s.corners[0]);
  Errors e;
  for (std::size_t k = 1; k < s.frames.size(); ++k) {
    const TrackSession::Step step = session.track(s.frames[k]);
    EXPECT_TRUE(step.track.ok()) << "frame " << k << ": " << step.track.reason;
    if (!step.cMo) {
      ADD_FAILURE() << "frame " << k << ": no pose";
      continue;
    }
    const PoseError p = poseError(*step.cMo, s.poses[k]);
    e.corner_px = std::max(e.corner_px, cornerError(step.track.corners, s.corners[k]));
    e.translation_m = std::max(e.translation_m, p.translation_m);
    e.rotation_deg = std::max(e.rotation_deg, p.rotation_rad / kDegree);
  }
  return e;
}

TEST(LensTracking, PosesThroughADistortedLens) {
  const LensSequence s = render(8);
  const testing::TempDir dir("lens_tracking");
  {
    cv::FileStorage fs(dir / "camera.yml", cv::FileStorage::WRITE);
    const PinholeCamera& c = s.camera.pinhole;
    fs << "image_width" << c.width << "image_height" << c.height
       << "camera_matrix" << cv::Mat(cv::Matx33d(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1))
       << "distortion_coefficients" << cv::Mat(s.camera.lens.brown);
  }
  TrackRequest from_file;
  from_file.camera_path = dir / "camera.yml";
  const Errors corners = trackOf(s, from_file);
  TrackRequest pose_warp = from_file;
  pose_warp.learn.warp = WarpType::Pose;
  const Errors pose = trackOf(s, pose_warp);
  TrackRequest no_lens;
  no_lens.camera = CalibratedCamera(s.camera.pinhole);
  const Errors ignored = trackOf(s, no_lens);

  // Measured: 0.04 px, 1.2 mm, 0.11 deg (corners); 0.05 px, 2.6 mm, 0.26 deg (pose warp).
  for (const Errors& e : {corners, pose}) {
    EXPECT_LT(e.corner_px, 0.25);
    EXPECT_LT(e.translation_m, 0.006);  // at 0.55 m
    EXPECT_LT(e.rotation_deg, 0.6);
  }
  // The lens ignored: the corners are as good, but their pinhole pose is off
  // by 5 cm and 5 degrees.
  EXPECT_GT(ignored.translation_m, 5 * std::max(corners.translation_m, pose.translation_m));
  EXPECT_GT(ignored.rotation_deg, 2.0);
  std::printf("worst errors: corners %.3f px %.4f m %.3f deg; pose warp %.3f px %.4f m %.3f deg; lens ignored %.3f px "
              "%.4f m %.3f deg\n",
              corners.corner_px, corners.translation_m, corners.rotation_deg, pose.corner_px, pose.translation_m,
              pose.rotation_deg, ignored.corner_px, ignored.translation_m, ignored.rotation_deg);
}

// The overlay through the lens: the pose's axes where the lens puts them and
// the target's edges bent as the lens bends them.
TEST(LensTracking, OverlayDrawsThePoseAxesAndTheBentEdges) {
  LensSequence s = render(1);
  // Near the camera: the edges reach where the lens bends them most.
  s.poses[0] = Pose::fromThetaU(Eigen::Vector3d(0, 0, 0.25), Eigen::Vector3d(0.1, -0.1, 0));
  TrackRow row;
  row.corners = s.camera.distort(projectCorners(s.camera.pinhole, s.target, s.poses[0]));
  row.cMo = s.poses[0];
  const OverlayGeometry g{s.camera, s.target.widthMetres(), s.target.heightMetres()};
  const cv::Mat gray(240, 320, CV_8U, cv::Scalar(128));
  const cv::Mat with = OverlayWriter::draw(gray, row, nullptr, &g);
  const cv::Mat without = OverlayWriter::draw(gray, row, nullptr);
  auto colourAt = [](const cv::Mat& img, const Eigen::Vector2d& p) {
    return img.at<cv::Vec3b>(static_cast<int>(std::lround(p.y())), static_cast<int>(std::lround(p.x())));
  };
  // Halfway along the x axis (red) and the y axis (green), through the lens.
  const double l = 0.25 * std::min(g.width_m, g.height_m);
  const cv::Vec3b x_axis = colourAt(with, s.camera.project(s.poses[0] * Eigen::Vector3d(l, 0, 0)));
  const cv::Vec3b y_axis = colourAt(with, s.camera.project(s.poses[0] * Eigen::Vector3d(0, l, 0)));
  EXPECT_GT(x_axis[2], 200);
  EXPECT_LT(x_axis[1], 100);
  EXPECT_GT(y_axis[1], 200);
  EXPECT_LT(y_axis[2], 100);
  EXPECT_EQ(colourAt(without, s.camera.project(s.poses[0] * Eigen::Vector3d(l, 0, 0))), cv::Vec3b(128, 128, 128));
  // The right edge's middle: the lens moves it off the chord between its corners.
  const Corners ideal = s.camera.undistort(row.corners);
  const Eigen::Vector2d bent = s.camera.distort(0.5 * (ideal[1] + ideal[2]));
  const Eigen::Vector2d chord = 0.5 * (row.corners[1] + row.corners[2]);
  ASSERT_GT((bent - chord).norm(), 2.0);
  EXPECT_GT(colourAt(with, bent)[1], 150);
  EXPECT_GT(colourAt(without, chord)[1], 150);
  EXPECT_EQ(colourAt(without, bent), cv::Vec3b(128, 128, 128));
}

}  // namespace
}  // namespace invjac
