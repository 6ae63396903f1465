#include "invjac/track/pose_from_corners.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <stdexcept>
#include <vector>

#include "invjac/core/angles.hpp"
#include "invjac/track/track_file.hpp"

namespace invjac {
// Named, so that a unity build does not merge these helpers with other files' anonymous ones.
namespace corner_pose_detail {
namespace {

// Ties between the two IPPE poses: within this factor of reprojection error
// (plus a floor for exact corners), the previous pose decides.
constexpr double kAmbiguityRatio = 1.5;
constexpr double kAmbiguityFloorPx = 0.05;

double reprojectionRms(const PinholeCamera& cam, const std::vector<cv::Point3d>& object, const Corners& corners,
                       const Pose& cMo) {
  double sum = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector3d Xc = cMo * Eigen::Vector3d(object[i].x, object[i].y, object[i].z);
    if (!(Xc.z() > 0)) return std::numeric_limits<double>::infinity();
    sum += (cam.project(Xc) - corners[i]).squaredNorm();
  }
  return std::sqrt(sum / 4);
}

Pose toPose(const cv::Mat& rvec, const cv::Mat& tvec) {
  return Pose::fromThetaU(Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)),
                          Eigen::Vector3d(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2)));
}

// Distance between poses for the tie-break: rotation angle plus translation
// relative to the depth.
double poseDistance(const Pose& a, const Pose& b) {
  const PoseError e = poseError(a, b);
  return e.rotation_rad + e.translation_m / std::max(1e-9, b.translation().z());
}

}  // namespace
}  // namespace corner_pose_detail


CornerPoseEstimator::CornerPoseEstimator(const PinholeCamera& camera, double width_m, double height_m)
    : CornerPoseEstimator(CalibratedCamera(camera), width_m, height_m) {}

CornerPoseEstimator::CornerPoseEstimator(const CalibratedCamera& camera, double width_m, double height_m)
    : camera_(camera.pinhole), calibrated_(camera), width_m_(width_m), height_m_(height_m) {
  calibrated_.validate();
  if (!(std::isfinite(width_m) && width_m > 0 && std::isfinite(height_m) && height_m > 0))
    throw std::invalid_argument("pose from corners: the target size must be positive");
}

std::optional<CornerPose> CornerPoseEstimator::estimate(const Corners& observed, const Pose* previous) const {
  namespace d = corner_pose_detail;
  const Corners corners = calibrated_.undistort(observed);
  for (const auto& p : corners)
    if (!p.allFinite()) return std::nullopt;
  const double hw = 0.5 * width_m_, hh = 0.5 * height_m_;
  const std::vector<cv::Point3d> object = {{-hw, -hh, 0}, {hw, -hh, 0}, {hw, hh, 0}, {-hw, hh, 0}};
  std::vector<cv::Point2d> image;
  for (const auto& p : corners) image.emplace_back(p.x(), p.y());
  const cv::Matx33d K(camera_.fx, 0, camera_.cx, 0, camera_.fy, camera_.cy, 0, 0, 1);

  std::vector<cv::Mat> rvecs, tvecs;
  try {
    cv::solvePnPGeneric(object, image, K, cv::noArray(), rvecs, tvecs, false, cv::SOLVEPNP_IPPE);
  } catch (const cv::Exception&) {
    return std::nullopt;  // degenerate corners (collinear, coincident)
  }
  // Candidates in front of the camera, best reprojection first.
  struct Candidate { cv::Mat r, t; Pose pose; double err; };
  std::vector<Candidate> cands;
  for (std::size_t i = 0; i < rvecs.size(); ++i) {
    const Pose p = d::toPose(rvecs[i], tvecs[i]);
    const double err = d::reprojectionRms(camera_, object, corners, p);
    if (std::isfinite(err)) cands.push_back({rvecs[i], tvecs[i], p, err});
  }
  if (cands.empty()) return std::nullopt;
  std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) { return a.err < b.err; });
  std::size_t pick = 0;
  if (previous && cands.size() > 1 && cands[1].err <= d::kAmbiguityRatio * cands[0].err + d::kAmbiguityFloorPx &&
      d::poseDistance(cands[1].pose, *previous) < d::poseDistance(cands[0].pose, *previous))
    pick = 1;

  cv::Mat r = cands[pick].r.clone(), t = cands[pick].t.clone();
  cv::solvePnPRefineLM(object, image, K, cv::noArray(), r, t);
  CornerPose out{d::toPose(r, t), 0};
  out.reprojection_px = d::reprojectionRms(camera_, object, corners, out.cMo);
  // LM never makes the fit worse; if it left the camera's front, keep IPPE's.
  if (!std::isfinite(out.reprojection_px) || out.reprojection_px > cands[pick].err)
    out = {cands[pick].pose, cands[pick].err};
  return out;
}

PoseTrackError comparePoses(const std::vector<TrackRow>& rows, const std::vector<Pose>& truth) {
  PoseTrackError e;
  for (const TrackRow& r : rows) {
    if (r.frame < 0 || static_cast<std::size_t>(r.frame) >= truth.size()) continue;
    if (!r.cMo) {
      ++e.without_pose;
      continue;
    }
    const PoseError d = poseError(*r.cMo, truth[static_cast<std::size_t>(r.frame)]);
    ++e.compared;
    e.translation_mean_m += d.translation_m;
    e.rotation_mean_deg += d.rotation_rad / kDegree;
    e.translation_max_m = std::max(e.translation_max_m, d.translation_m);
    e.rotation_max_deg = std::max(e.rotation_max_deg, d.rotation_rad / kDegree);
  }
  if (e.compared > 0) {
    e.translation_mean_m /= e.compared;
    e.rotation_mean_deg /= e.compared;
  }
  return e;
}

}  // namespace invjac
