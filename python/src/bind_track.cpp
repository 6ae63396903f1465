// invjac.Tracker: the hyperplane tracker on NumPy frames, the same
// HyperplaneTracker invjac-track drives (so the same corners frame by frame).
#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <optional>

#include "bindings.hpp"
#include "convert.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/geometry/camera_io.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/model_io.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/tracker.hpp"
#include "invjac/track/warp.hpp"

namespace invjac::python {

namespace {

struct TrackResult {
  py::array_t<double> corners;
  bool ok = true;
  double correlation = 0, ms = 0;
  int iterations = 0;
  std::string reason;
  py::object pose = py::none();  // 4 x 4 cMo when the tracker knows the camera and the target size
  std::string status() const { return ok ? "ok" : "lost"; }
};

struct TrackingOptions {
  bool refine = false, constant_velocity = false;
  int iterations = 4;
  double min_correlation = 0.75;

  TrackOptions toTrackOptions() const {
    // The same ranges invjac-track enforces (NaN fails both comparisons).
    if (!(min_correlation >= -1 && min_correlation <= 1))
      throw py::value_error("min_correlation must be in [-1, 1]");
    if (iterations < 1 || iterations > 1000) throw py::value_error("iterations must be in [1, 1000]");
    TrackOptions t;
    t.refine = refine;
    t.constant_velocity = constant_velocity;
    t.iterations = iterations;
    t.loss.min_correlation = min_correlation;
    return t;
  }
};

PinholeCamera cameraFrom(const py::object& camera) {
  if (py::isinstance<py::str>(camera)) {
    try {
      return loadCameraJson(camera.cast<std::string>());
    } catch (const std::runtime_error& e) {
      raiseReadError(camera.cast<std::string>(), e.what());
    }
  }
  return camera.cast<PinholeCamera>();
}

class Tracker {
 public:
  Tracker(std::unique_ptr<HyperplaneTracker> t, std::optional<PinholeCamera> camera, std::optional<std::array<double, 2>> size)
      : tracker_(std::move(t)), camera_(camera), size_(size) {}

  void initialize(const py::object& frame, const py::object& corners) {
    py::object keep;
    const cv::Mat gray = grayImage(frame, keep, "frame");
    const Corners c = toCorners(corners, "corners");
    InterruptibleCall call;
    try {
      py::gil_scoped_release release;  // learning runs on the library's threads
      std::lock_guard<std::mutex> lock(mutex_);
      tracker_->initialize(gray, c);
      initialized_ = true;
      frame_size_ = gray.size();
      const TrackerModel& m = tracker_->model();
      if (camera_ && size_ && m.config.warp == WarpType::Homography)
        corner_pose_ = std::make_unique<PoseWarp>(m.config.template_width, m.config.template_height, *camera_,
                                                  (*size_)[0], (*size_)[1]);
    } catch (const Interrupted&) {
      call.raiseIfInterrupted();
      throw;
    }
  }

  TrackResult track(const py::object& frame) {
    py::object keep;
    const cv::Mat gray = grayImage(frame, keep, "frame");
    // Another size would be sampled as if nothing changed (the learned
    // positions are in the first frame's pixels).
    if (initialized_ && gray.size() != frame_size_)
      throw std::invalid_argument("frame: " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows) +
                                  ", but the tracker was initialized on " + std::to_string(frame_size_.width) + "x" +
                                  std::to_string(frame_size_.height) + " frames");
    TrackStep step;
    double ms = 0;
    std::optional<Pose> pose;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      if (!initialized_) throw std::logic_error("tracker: initialize(frame, corners) before track()");
      const Stopwatch watch;
      step = tracker_->track(gray);
      ms = watch.ms();
      pose = poseOf(step);
    }
    TrackResult r;
    r.corners = toArray(step.corners);
    r.ok = step.ok;
    r.correlation = step.correlation;
    r.ms = ms;
    r.iterations = step.iterations;
    r.reason = step.reason;
    if (pose) r.pose = toArray(*pose);
    return r;
  }

  void save(const std::string& path) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!initialized_) throw std::logic_error("tracker: nothing learned yet");
    try {
      saveTrackerModel(path, tracker_->model());
    } catch (const std::runtime_error& e) {
      raiseOSError(e.what());
    }
  }

  const TrackerModel& model() const {
    if (!initialized_) throw std::logic_error("tracker: no model before initialize()");
    return tracker_->model();
  }
  bool initialized() const { return initialized_; }

 private:
  // The pose warp tracks the pose itself; a homography track gets its pose
  // from the corners (planar PnP) when the camera and target size are known.
  std::optional<Pose> poseOf(const TrackStep& step) const {
    if (tracker_->model().config.warp == WarpType::Pose) return tracker_->state().cMo;
    if (!corner_pose_) return std::nullopt;
    try {
      return corner_pose_->fromCorners(step.corners).cMo;
    } catch (const std::invalid_argument&) {
      return std::nullopt;  // no pose puts these corners in front of the camera
    }
  }

  std::unique_ptr<HyperplaneTracker> tracker_;
  std::optional<PinholeCamera> camera_;
  std::optional<std::array<double, 2>> size_;
  std::unique_ptr<PoseWarp> corner_pose_;
  bool initialized_ = false;
  cv::Size frame_size_;
  std::mutex mutex_;
};

std::optional<std::array<double, 2>> targetSize(const py::object& size) {
  if (size.is_none()) return std::nullopt;
  const Eigen::VectorXd v = toVector(size, "target_size");
  if (v.size() != 2 || !(v(0) > 0) || !(v(1) > 0) || !v.allFinite())
    throw py::value_error("target_size: expected (width_m, height_m), two positive finite numbers");
  return std::array<double, 2>{v(0), v(1)};
}

std::unique_ptr<Tracker> learnedTracker(const py::object& frame, const py::object& corners, int points,
                                        const std::string& warp, bool refine, const std::string& layout, bool normalize,
                                        const std::optional<std::vector<double>>& ranges, int samples,
                                        std::uint64_t seed, int threads, int iterations, double min_correlation,
                                        bool constant_velocity, const py::object& camera, const py::object& target_size,
                                        bool progress) {
  LearnConfig learn;
  learn.warp = warpTypeFromString(warp);
  learn.layout = sampleLayoutFromString(layout);
  learn.points = points;
  learn.normalize = normalize;
  if (ranges) learn.ranges = *ranges;
  if (samples < 0) throw py::value_error("samples must be >= 0 (0: 3 x points)");
  learn.samples_per_level = samples;
  learn.seed = seed;
  if (threads < 0 || threads > 1024) throw py::value_error("threads must be in [0, 1024] (0: all cores)");
  learn.threads = threads;
  learn.progress = progress;
  std::optional<PinholeCamera> cam;
  if (!camera.is_none()) cam = cameraFrom(camera);
  const auto size = targetSize(target_size);
  if (learn.warp == WarpType::Pose) {
    if (!cam || !size) throw py::value_error("warp='pose' needs camera= and target_size=(width_m, height_m)");
    learn.camera = *cam;
    learn.target_width_m = (*size)[0];
    learn.target_height_m = (*size)[1];
  }
  learn.validate();
  const TrackingOptions o{refine, constant_velocity, iterations, min_correlation};
  auto t = std::make_unique<Tracker>(std::make_unique<HyperplaneTracker>(learn, o.toTrackOptions()), cam, size);
  t->initialize(frame, corners);
  return t;
}

std::unique_ptr<Tracker> loadedTracker(const std::string& path, const py::object& frame, const py::object& corners,
                                       bool refine, int iterations, double min_correlation, bool constant_velocity,
                                       const py::object& camera, const py::object& target_size) {
  TrackerModel model;
  try {
    py::gil_scoped_release release;
    model = loadTrackerModel(path);
  } catch (const std::runtime_error& e) {
    raiseReadError(path, e.what());
  }
  std::optional<PinholeCamera> cam;
  if (!camera.is_none()) cam = cameraFrom(camera);
  auto size = targetSize(target_size);
  if (model.config.warp == WarpType::Pose) {
    LearnConfig requested = model.config;
    if (cam) requested.camera = *cam;
    if (size) requested.target_width_m = (*size)[0], requested.target_height_m = (*size)[1];
    const ModelFit fit = checkModelFits(model, requested);
    if (!fit.ok()) throw py::value_error(path + ": " + fit.message);
  }
  const TrackingOptions o{refine, constant_velocity, iterations, min_correlation};
  auto t = std::make_unique<Tracker>(std::make_unique<HyperplaneTracker>(std::move(model), o.toTrackOptions()), cam, size);
  if (frame.is_none() != corners.is_none()) throw py::value_error("give both frame and corners, or neither");
  if (!frame.is_none()) t->initialize(frame, corners);
  return t;
}

// Frames of a video, image pattern, sequence folder or camera, as invjac-track reads them.
class Frames {
 public:
  explicit Frames(const std::string& spec) {
    try {
      source_ = std::make_unique<FrameSource>(spec);
    } catch (const std::runtime_error& e) {
      raiseOSError(e.what());
    }
  }
  py::object next() {
    cv::Mat gray;
    FrameSource::Status s;
    {
      py::gil_scoped_release release;
      s = source_->next(gray);
    }
    if (s == FrameSource::Status::End) throw py::stop_iteration();
    if (s == FrameSource::Status::Unreadable) raiseOSError(source_->unreadableReason());
    return toArray(gray);
  }
  int index() const { return source_->index(); }
  const std::string& folder() const { return source_->sequenceFolder(); }

 private:
  std::unique_ptr<FrameSource> source_;
};

py::tuple readTrack(const std::string& path) {
  std::vector<TrackRow> rows;
  try {
    rows = readCornerTrack(path);
  } catch (const std::runtime_error& e) {
    raiseReadError(path, e.what());
  }
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::array_t<int> frames(n);
  py::array_t<double> corners({n, py::ssize_t{4}, py::ssize_t{2}});
  py::array_t<bool> ok(n);
  auto c = corners.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const TrackRow& r = rows[static_cast<std::size_t>(i)];
    frames.mutable_data()[i] = r.frame;
    ok.mutable_data()[i] = r.ok;
    for (py::ssize_t k = 0; k < 4; ++k) {
      c(i, k, 0) = r.corners[static_cast<std::size_t>(k)].x();
      c(i, k, 1) = r.corners[static_cast<std::size_t>(k)].y();
    }
  }
  return py::make_tuple(frames, corners, ok);
}

}  // namespace

void bindTrack(py::module_& m) {
  py::class_<TrackResult>(m, "TrackResult", "The outcome of Tracker.track() on one frame.")
      .def_readonly("corners", &TrackResult::corners, "4 x 2 corners TL, TR, BR, BL (the last good ones when lost)")
      .def_property_readonly("status", &TrackResult::status, "'ok' or 'lost'")
      .def_readonly("ok", &TrackResult::ok)
      .def_readonly("correlation", &TrackResult::correlation, "NCC of the samples with the template")
      .def_readonly("ms", &TrackResult::ms, "milliseconds spent in the C++ track() call")
      .def_readonly("iterations", &TrackResult::iterations, "predictor iterations spent")
      .def_readonly("reason", &TrackResult::reason, "why the frame is lost ('' when ok)")
      .def_readonly("pose", &TrackResult::pose,
                    "4 x 4 cMo (target in camera frame) when the tracker has a camera and target size, else None")
      .def("__repr__", [](const TrackResult& r) {
        return "TrackResult(status='" + r.status() + "', correlation=" + std::to_string(r.correlation) +
               ", ms=" + std::to_string(r.ms) + ")";
      });

  py::class_<Tracker>(m, "Tracker",
                      "Hyperplane template tracker (learned J⊕ cascade). Tracker(frame, corners, ...) learns on "
                      "the frame; Tracker.load(path) reads a model saved by save() or invjac-track --save-model.")
      .def(py::init(&learnedTracker), py::arg("frame"), py::arg("corners"), py::arg("points") = 400,
           py::arg("warp") = "homography", py::arg("refine") = false, py::arg("layout") = "grid",
           py::arg("normalize") = true, py::arg("ranges") = py::none(), py::arg("samples") = 0,
           py::arg("seed") = 1, py::arg("threads") = 0, py::arg("iterations") = 4,
           py::arg("min_correlation") = 0.75, py::arg("constant_velocity") = false, py::arg("camera") = py::none(),
           py::arg("target_size") = py::none(), py::arg("progress") = false,
           "Learns on `frame` (uint8 gray or BGR) inside `corners` (4 x 2, TL, TR, BR, BL). warp is 'homography' "
           "or 'pose' (needs camera= (Camera or camera.json path) and target_size=(w_m, h_m)); with a camera and "
           "target size every TrackResult carries the pose.")
      .def_static("load", &loadedTracker, py::arg("path"), py::arg("frame") = py::none(),
                  py::arg("corners") = py::none(), py::arg("refine") = false, py::arg("iterations") = 4,
                  py::arg("min_correlation") = 0.75, py::arg("constant_velocity") = false,
                  py::arg("camera") = py::none(), py::arg("target_size") = py::none(),
                  "Loads a model file; with frame and corners it is placed at once, otherwise call initialize().")
      .def("initialize", &Tracker::initialize, py::arg("frame"), py::arg("corners"),
           "Places the tracker on a frame (a learned tracker learns again there; a loaded one only places its model).")
      .def("track", &Tracker::track, py::arg("frame"), "Tracks the next frame from the previous estimate.")
      .def("save", &Tracker::save, py::arg("path"), "Writes the learned model (atomically).")
      .def_property_readonly("warp", [](const Tracker& t) { return toString(t.model().config.warp); })
      .def_property_readonly("points", [](const Tracker& t) { return t.model().points.size(); }, "sample points on the template")
      .def_property_readonly("learn_ms", [](const Tracker& t) { return t.model().learn_ms; })
      .def_property_readonly("template_size", [](const Tracker& t) {
        return py::make_tuple(t.model().config.template_width, t.model().config.template_height);
      });

  py::class_<Frames>(m, "FrameSource",
                     "Gray uint8 frames of a video, an image pattern (frames/%04d.png), a sequence folder or a "
                     "camera index, read as invjac-track reads them. Iterable.")
      .def(py::init<const std::string&>(), py::arg("spec"))
      .def("__iter__", [](Frames& f) -> Frames& { return f; })
      .def("__next__", &Frames::next)
      .def_property_readonly("index", &Frames::index, "index of the frame read last (0 for the first)")
      .def_property_readonly("sequence_folder", &Frames::folder, "the sequence folder ('' for other sources)");

  m.def("read_track", &readTrack, py::arg("path"),
        "Reads a track or ground-truth CSV: (frames (N,), corners (N, 4, 2), ok (N,)).");
}

}  // namespace invjac::python
