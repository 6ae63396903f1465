#pragma once
// One way to set up a track for every front (invjac-track, the Python
// Tracker): a TrackRequest says what the caller asked for; TrackSetup
// resolves it against the frames and, for a sequence folder, the folder's
// files, then builds the tracker. The fronts only parse and print.
//
// Resolution:
//  - initial corners: TrackRequest::corners, else TrackRequest::corner_file
//    (corner_file.hpp), else the ground truth's row of the first frame;
//  - ground truth: TrackRequest::ground_truth_path, else the folder's
//    groundtruth.csv (a broken default one is only a warning when the
//    corners are given);
//  - camera: TrackRequest::camera, else TrackRequest::camera_path (any
//    format of calibration_io.hpp; TrackRequest::camera_name chooses in a
//    file of several cameras), else the folder's camera.json; it must have
//    the frames' size (intrinsics are in pixels of one image size);
//  - a camera with lens distortion: the tracker sees the frames undistorted
//    (UndistortingTracker) and the corners stay in the frames as read; the
//    pose from corners undistorts them first;
//  - target size: TrackRequest::target_size, else the folder's target.json;
//  - the pose warp takes the camera and the target size; a corner track
//    (homography or a baseline) gets the pose of its corners per frame
//    (CornerPoseEstimator) when a camera or a target size is given.
// Library messages name the request's fields (`TrackRequest::corner_file`,
// `TrackerLearnOptions::warp`): each front shows its own names (field_names.hpp).
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/lens.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/frame_tracker.hpp"
#include "invjac/track/model_io.hpp"
#include "invjac/track/pose_from_corners.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/tracker.hpp"

namespace invjac {

enum class TrackMethod { Hyperplane, LucasKanade, Ecc };
std::string toString(TrackMethod method);  // "invjac", "lk-ceres", "ecc"
// Throws std::invalid_argument naming the known methods.
TrackMethod trackMethodFromString(const std::string& name);
std::vector<std::string> trackMethodNames();

struct TrackRequest {
  TrackMethod method = TrackMethod::Hyperplane;
  // How the hyperplane tracker learns (camera and target size of the pose
  // warp: from the fields below) and which of these fields the caller set
  // (those must agree with a loaded model).
  TrackerLearnOptions learn;
  ExplicitLearnOptions given;
  // A model instead of learning: the one given, else the file model_path
  // ("": learn).
  std::shared_ptr<const TrackerModel> model;
  std::string model_path;
  TrackOptions track;      // the hyperplane tracker
  // The baselines; the loss test of every method is track.loss.
  BaselineOptions baseline;

  std::optional<Corners> corners;
  std::string corner_file;
  std::string ground_truth_path;
  std::optional<CalibratedCamera> camera;
  std::string camera_path;
  std::string camera_name;  // CameraQuery::name, for a file of several cameras
  std::optional<std::array<double, 2>> target_size;  // width, height in metres

  // Throws std::invalid_argument naming the first bad field. The learning
  // options are checked by the set-up, once the pose warp's camera and
  // target size are known.
  void validate() const;
};

// A camera of another size than the frames' would be used silently wrong:
// throws std::invalid_argument (`what` names the camera: its file).
void checkCameraSize(const PinholeCamera& camera, const cv::Size& frames, const std::string& what);

class TrackSetup {
 public:
  // The frames' sequence folder ("" for other sources), their size and the
  // first frame's number. Throws std::invalid_argument for a request that
  // cannot be resolved (no corners, a camera of another size, a pose warp
  // without camera or target size, options the method does not take, a
  // model that does not fit), std::runtime_error for a file that cannot be
  // read.
  TrackSetup(TrackRequest request, const std::string& folder, const cv::Size& frame_size, int first_frame = 0);

  const Corners& initialCorners() const { return corners_; }
  const std::optional<std::vector<TrackRow>>& groundTruth() const { return ground_truth_; }
  // The pose of a corner track's corners (nullopt: none asked for).
  const std::optional<CornerPoseEstimator>& cornerPose() const { return corner_pose_; }
  // The camera resolved (the pose warp's or the corner pose's).
  const std::optional<CalibratedCamera>& camera() const { return camera_; }
  // The target size resolved with it (width, height in metres).
  const std::optional<std::array<double, 2>>& targetSize() const { return target_size_; }
  const TrackRequest& request() const { return request_; }
  // What the set-up did not use and why (e.g. a broken default ground truth).
  const std::vector<std::string>& warnings() const { return warnings_; }

  // The tracker, to be initialised on the first frame at initialCorners():
  // a HyperplaneTracker that learns there or places the loaded model, or a
  // baseline; behind an UndistortingTracker when the camera has distortion
  // (hyperplaneOf() finds the hyperplane tracker in it).
  std::unique_ptr<FrameTracker> makeTracker() const;

 private:
  void resolveGroundTruth(const std::string& folder);
  void resolveCorners(int first_frame);
  void resolveGeometry(const std::string& folder, const cv::Size& frame_size);
  void resolveModel();
  std::unique_ptr<FrameTracker> makePinholeTracker() const;

  TrackRequest request_;
  Corners corners_{};
  std::optional<std::vector<TrackRow>> ground_truth_;
  std::optional<CalibratedCamera> camera_;
  std::optional<std::array<double, 2>> target_size_;
  std::optional<CornerPoseEstimator> corner_pose_;
  std::vector<std::string> warnings_;
};

// A tracker and the pose of its estimate, frame by frame, as runTracking
// drives them over a FrameSource: for callers that hand frames one at a
// time (the Python Tracker).
class TrackSession {
 public:
  // The tracker and the corner pose of `setup` (the camera's size is checked
  // against every first frame).
  explicit TrackSession(const TrackSetup& setup);

  struct Step {
    TrackStep track;
    std::optional<Pose> cMo;  // the target's pose: the pose warp's state, or from the corners
    double ms = 0;            // in the tracker's track()
  };
  // Places (learning or placing the model) at `corners`; the frame's size
  // is the one track() then accepts. Returns the pose of the corners.
  std::optional<Pose> initialize(const cv::Mat& frame, const Corners& corners);
  // Throws std::invalid_argument for a frame of another size than the
  // first's (as FrameSource does), std::logic_error before initialize().
  Step track(const cv::Mat& frame);

  FrameTracker& tracker() { return *tracker_; }
  const FrameTracker& tracker() const { return *tracker_; }
  // The hyperplane tracker (nullptr for a baseline).
  const HyperplaneTracker* hyperplane() const { return hyperplane_; }
  bool initialized() const { return initialized_; }

 private:
  std::optional<Pose> poseOf(const Corners& corners);

  std::unique_ptr<FrameTracker> tracker_;
  const HyperplaneTracker* hyperplane_ = nullptr;
  std::optional<CalibratedCamera> camera_;
  std::optional<CornerPoseEstimator> corner_pose_;
  std::optional<Pose> previous_pose_;
  cv::Size size_;
  bool initialized_ = false;
};

}  // namespace invjac
