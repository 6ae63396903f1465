#include "invjac/track/track_setup.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "invjac/core/stopwatch.hpp"
#include "invjac/geometry/calibration_io.hpp"
#include "invjac/track/corner_file.hpp"
#include "invjac/track/sequence_defaults.hpp"
#include "invjac/track/undistorting_tracker.hpp"

namespace invjac {

namespace {

const std::vector<std::pair<TrackMethod, std::string>>& methods() {
  static const std::vector<std::pair<TrackMethod, std::string>> names = {
      {TrackMethod::Hyperplane, "invjac"}, {TrackMethod::LucasKanade, "lk-ceres"}, {TrackMethod::Ecc, "ecc"}};
  return names;
}

}  // namespace

std::string toString(TrackMethod method) {
  for (const auto& [m, name] : methods())
    if (m == method) return name;
  return "?";
}

TrackMethod trackMethodFromString(const std::string& name) {
  for (const auto& [m, n] : methods())
    if (n == name) return m;
  std::string known;
  for (const auto& n : trackMethodNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown tracking method '" + name + "' (known: " + known + ")");
}

std::vector<std::string> trackMethodNames() {
  std::vector<std::string> names;
  for (const auto& m : methods()) names.push_back(m.second);
  return names;
}

void TrackRequest::validate() const {
  if (method == TrackMethod::Hyperplane) {
    track.validate();
  } else {
    baseline.validate();
    track.loss.validate();
    if (!model_path.empty() || model || track.refine)
      throw std::invalid_argument(
          "TrackRequest::model_path and TrackOptions::refine apply to TrackRequest::method invjac only");
    if (learn.warp != WarpType::Homography)
      throw std::invalid_argument("TrackerLearnOptions::warp pose needs TrackRequest::method invjac");
  }
  if (!camera_name.empty() && camera_path.empty())
    throw std::invalid_argument("TrackRequest::camera_name chooses a camera of TrackRequest::camera_path, which is not given");
  if (corners && !corner_file.empty())
    throw std::invalid_argument("TrackRequest::corners and TrackRequest::corner_file exclude each other");
  if (target_size && !((*target_size)[0] > 0 && (*target_size)[1] > 0 && std::isfinite((*target_size)[0]) &&
                       std::isfinite((*target_size)[1])))
    throw std::invalid_argument("TrackRequest::target_size: the target size must be positive and finite");
}

void checkCameraSize(const PinholeCamera& camera, const cv::Size& frames, const std::string& what) {
  if (camera.width != frames.width || camera.height != frames.height)
    throw std::invalid_argument(what + ": the camera is " + std::to_string(camera.width) + "x" +
                                std::to_string(camera.height) + " but the frames are " + std::to_string(frames.width) +
                                "x" + std::to_string(frames.height) +
                                "; calibrate at the frames' size or scale the intrinsics");
}

TrackSetup::TrackSetup(TrackRequest request, const std::string& folder, const cv::Size& frame_size, int first_frame)
    : request_(std::move(request)) {
  request_.validate();
  resolveGroundTruth(folder);
  resolveCorners(first_frame);
  resolveGeometry(folder, frame_size);
  resolveModel();
}

void TrackSetup::resolveGroundTruth(const std::string& folder) {
  const std::string& given = request_.ground_truth_path;
  const std::string path = given.empty() ? sequenceGroundTruthPath(folder) : given;
  if (path.empty()) return;
  try {
    ground_truth_ = readCornerTrack(path);
  } catch (const std::exception& e) {
    // A broken default file does not stop a run whose corners are given.
    if (!given.empty() || (!request_.corners && request_.corner_file.empty())) throw;
    warnings_.push_back(std::string(e.what()) + "; tracking from TrackRequest::corners without ground truth");
  }
}

void TrackSetup::resolveCorners(int first_frame) {
  if (request_.corners) {
    corners_ = *request_.corners;
  } else if (!request_.corner_file.empty()) {
    corners_ = readCornerFile(request_.corner_file, "TrackRequest::corner_file");
  } else if (const auto first = ground_truth_ ? firstFrameCorners(*ground_truth_, first_frame) : std::nullopt) {
    corners_ = *first;
  } else {
    throw std::invalid_argument("TrackRequest::corners is required (no ground truth row for frame " +
                                std::to_string(first_frame) + " to take the initial corners from)");
  }
}

void TrackSetup::resolveGeometry(const std::string& folder, const cv::Size& frame_size) {
  const bool pose_warp = request_.learn.warp == WarpType::Pose;
  const bool corner_pose = !pose_warp && (request_.camera || !request_.camera_path.empty() || request_.target_size);
  if (!pose_warp && !corner_pose) return;
  const std::string what = pose_warp ? "the pose warp" : "the pose output";
  std::string camera_name = "TrackRequest::camera";
  if (request_.camera) {
    camera_ = *request_.camera;
  } else {
    camera_name = request_.camera_path.empty() ? sequenceCameraPath(folder) : request_.camera_path;
    if (camera_name.empty()) throw std::invalid_argument(what + " needs a camera (TrackRequest::camera_path)");
    CameraQuery query;
    query.name = request_.camera_name;
    query.width = frame_size.width;
    query.height = frame_size.height;
    camera_ = loadCalibration(camera_name, query);
  }
  checkCameraSize(camera_->pinhole, frame_size, camera_name);
  std::array<double, 2> wh{};
  if (request_.target_size) {
    wh = *request_.target_size;
  } else if (const auto from_folder = sequenceTargetSize(folder)) {
    wh = *from_folder;
  } else {
    throw std::invalid_argument(what + " needs the target size (TrackRequest::target_size)");
  }
  target_size_ = wh;
  if (pose_warp) {
    request_.learn.camera = camera_->pinhole;
    request_.learn.target_width_m = wh[0];
    request_.learn.target_height_m = wh[1];
  } else {
    corner_pose_.emplace(*camera_, wh[0], wh[1]);
  }
}

void TrackSetup::resolveModel() {
  if (request_.method != TrackMethod::Hyperplane) return;
  if (!request_.model && request_.model_path.empty()) {
    request_.learn.validate();
    return;
  }
  if (!request_.model) request_.model = std::make_shared<const TrackerModel>(loadTrackerModel(request_.model_path));
  const ModelFit fit = checkModelFits(*request_.model, request_.learn, request_.given);
  if (!fit.ok()) throw std::invalid_argument("TrackRequest::model_path " + request_.model_path + ": " + fit.message);
}

std::unique_ptr<FrameTracker> TrackSetup::makeTracker() const {
  std::unique_ptr<FrameTracker> tracker = makePinholeTracker();
  if (camera_ && camera_->distorted()) return std::make_unique<UndistortingTracker>(std::move(tracker), *camera_);
  return tracker;
}

std::unique_ptr<FrameTracker> TrackSetup::makePinholeTracker() const {
  switch (request_.method) {
    case TrackMethod::Hyperplane:
      if (request_.model) return std::make_unique<HyperplaneTracker>(*request_.model, request_.track);
      return std::make_unique<HyperplaneTracker>(request_.learn, request_.track);
    case TrackMethod::LucasKanade:
    case TrackMethod::Ecc: {
      BaselineOptions b = request_.baseline;
      b.loss = request_.track.loss;
      if (request_.method == TrackMethod::Ecc) return std::make_unique<EccTracker>(b);
      return std::make_unique<LucasKanadeTracker>(b);
    }
  }
  throw std::logic_error("TrackSetup: unknown method");
}

TrackSession::TrackSession(const TrackSetup& setup)
    : tracker_(setup.makeTracker()), camera_(setup.camera()), corner_pose_(setup.cornerPose()) {
  hyperplane_ = hyperplaneOf(*tracker_);
}

std::optional<Pose> TrackSession::poseOf(const Corners& corners) {
  if (hyperplane_ && hyperplane_->model().config.warp == WarpType::Pose) return hyperplane_->state().cMo;
  if (!corner_pose_) return std::nullopt;
  const auto p = corner_pose_->estimate(corners, previous_pose_ ? &*previous_pose_ : nullptr);
  if (!p) return std::nullopt;
  previous_pose_ = p->cMo;
  return p->cMo;
}

std::optional<Pose> TrackSession::initialize(const cv::Mat& frame, const Corners& corners) {
  if (camera_) checkCameraSize(camera_->pinhole, frame.size(), "camera");
  initialized_ = false;
  tracker_->initialize(frame, corners);
  size_ = frame.size();
  previous_pose_.reset();
  initialized_ = true;
  return poseOf(corners);
}

TrackSession::Step TrackSession::track(const cv::Mat& frame) {
  if (!initialized_) throw std::logic_error("tracker: initialize(frame, corners) before track()");
  if (frame.size() != size_)
    throw std::invalid_argument("tracker: the frame is " + std::to_string(frame.cols) + "x" +
                                std::to_string(frame.rows) + ", the first frame is " + std::to_string(size_.width) +
                                "x" + std::to_string(size_.height));
  Step s;
  const Stopwatch watch;
  s.track = tracker_->track(frame);
  s.ms = watch.ms();
  s.cMo = poseOf(s.track.corners);
  return s;
}

}  // namespace invjac
