#pragma once
// The 6-DOF pose of a planar target from its 4 tracked corners: what turns a
// homography track into a pose track (invjac-track --camera --target-size).
//
// Planar PnP by IPPE (Collins & Bartoli, OpenCV SOLVEPNP_IPPE) gives the two
// poses a plane seen in perspective admits; the one with the lower
// reprojection error is kept, or, when both fit about as well (the target
// nearly fronto-parallel, where the two mirror tilts look alike), the one
// nearest to the previous frame's pose. Levenberg-Marquardt on the
// reprojection error (cv::solvePnPRefineLM) then refines it. Through a lens
// with distortion, the corners are undistorted first (lens.hpp): the
// reprojection error is then in ideal (undistorted) pixels.
#include <optional>
#include <vector>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/corners.hpp"
#include "invjac/geometry/lens.hpp"
#include "invjac/geometry/pose.hpp"

namespace invjac {

struct CornerPose {
  Pose cMo;
  double reprojection_px = 0;  // RMS over the 4 corners after refinement
};

class CornerPoseEstimator {
 public:
  // Throws std::invalid_argument for a bad camera or non-positive sizes.
  CornerPoseEstimator(const PinholeCamera& camera, double width_m, double height_m);
  CornerPoseEstimator(const CalibratedCamera& camera, double width_m, double height_m);

  // The target's pose for corners in corner order (TL, TR, BR, BL, pixels);
  // nullopt when the corners are not finite (or cannot be undistorted) or no
  // pose puts the target in front of the camera. `previous` breaks the
  // two-fold ambiguity.
  std::optional<CornerPose> estimate(const Corners& corners, const Pose* previous = nullptr) const;

  const PinholeCamera& camera() const { return camera_; }
  const LensDistortion& lens() const { return calibrated_.lens; }

 private:
  PinholeCamera camera_;
  CalibratedCamera calibrated_;  // camera_ and its lens
  double width_m_, height_m_;
};

// A pose track against ground-truth poses (poses.csv), matched by frame
// number (frame i of the track against pose i); rows without a pose are
// counted apart, not compared.
struct PoseTrackError {
  int compared = 0, without_pose = 0;
  double translation_mean_m = 0, translation_max_m = 0;
  double rotation_mean_deg = 0, rotation_max_deg = 0;
};
struct TrackRow;
PoseTrackError comparePoses(const std::vector<TrackRow>& rows, const std::vector<Pose>& truth);

}  // namespace invjac
