// invjac.Tracker: the hyperplane tracker on NumPy frames, set up by the same
// TrackSetup as invjac-track (so the same corners and poses frame by frame).
#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <optional>

#include "bindings.hpp"
#include "convert.hpp"
#include "invjac/core/field_names.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/io/gray_scale.hpp"
#include "invjac/track/model_io.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/track_setup.hpp"

namespace invjac::python {

namespace {

// The library names the fields of its options; Python users know them by the keywords.
const FieldNames kKeywords = {
    {"TrackRequest::corners", "corners"},
    {"TrackRequest::camera_path", "camera"},
    {"TrackRequest::camera", "camera"},
    {"TrackRequest::target_size", "target_size"},
    {"TrackRequest::model_path", "path"},
    {"TrackerLearnOptions::warp", "warp"},
    {"TrackerLearnOptions::layout", "layout"},
    {"TrackerLearnOptions::points", "points"},
    {"TrackerLearnOptions::normalize", "normalize"},
    {"TrackerLearnOptions::ranges", "ranges"},
    {"TrackerLearnOptions::samples_per_level", "samples"},
    {"TrackerLearnOptions::seed", "seed"},
    {"TrackerLearnOptions::threads", "threads"},
    {"TrackOptions::refine", "refine"},
    {"TrackOptions::constant_velocity", "constant_velocity"},
    {"CascadeOptions::iterations", "iterations"},
    {"LossOptions::min_correlation", "min_correlation"},
};

// Runs `f`, the library's std::invalid_argument raised as ValueError with the keywords' names.
template <typename F>
auto withKeywords(F&& f) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw py::value_error(renameFields(e.what(), kKeywords));
  }
}

std::string dtypeName(int depth) {
  switch (depth) {
    case CV_16U: return "uint16";
    case CV_32F: return "float32";
    case CV_64F: return "float64";
    default: return "uint8";
  }
}

struct TrackResult {
  py::array_t<double> corners;
  bool ok = true;
  double correlation = 0, ms = 0;
  int iterations = 0;
  std::string reason;
  py::object pose = py::none();  // 4 x 4 cMo when the tracker knows the camera and the target size
  std::string status() const { return ok ? "ok" : "lost"; }
};

// The keywords every Tracker takes: what to track with, camera and target
// size. A camera file is read on the first frame (its size chooses the camera).
void setGeometry(TrackRequest& r, const py::object& camera, const std::string& camera_name,
                 const py::object& target_size) {
  if (py::isinstance<py::str>(camera)) {
    r.camera_path = camera.cast<std::string>();
    r.camera_name = camera_name;
  } else if (py::isinstance<CalibratedCamera>(camera)) {
    r.camera = camera.cast<CalibratedCamera>();
  } else if (!camera.is_none()) {
    r.camera = CalibratedCamera(camera.cast<PinholeCamera>());
  }
  if (!camera_name.empty() && r.camera_path.empty())
    throw py::value_error("camera_name chooses a camera of a camera file: give camera= its path");
  if (!target_size.is_none()) {
    const Eigen::VectorXd v = toVector(target_size, "target_size");
    if (v.size() != 2) throw py::value_error("target_size: expected (width_m, height_m)");
    r.target_size = std::array<double, 2>{v(0), v(1)};
  }
}

void setTracking(TrackRequest& r, bool refine, int iterations, double min_correlation, bool constant_velocity) {
  r.track.refine = refine;
  r.track.cascade.iterations = iterations;
  r.track.loss.min_correlation = min_correlation;
  r.track.constant_velocity = constant_velocity;
}

class Tracker {
 public:
  explicit Tracker(TrackRequest request) : request_(std::move(request)) {
    withKeywords([&] {
      request_.validate();
      return 0;
    });
  }

  void initialize(const py::object& frame, const py::object& corners) {
    py::object keep;
    const cv::Mat image = frameImage(frame, keep, "frame");
    const Corners c = toCorners(corners, "corners");
    // Later frames are scaled to 8 bits as this one is, as invjac-track does.
    GrayScale scale;
    try {
      scale = GrayScale::forFirstFrame(image);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(std::string("frame: ") + e.what());
    }
    const cv::Mat gray = scale.apply(image);
    if (!request_.camera_path.empty()) {  // the first frame's size chooses the camera
      request_.camera = loadCamera(request_.camera_path, request_.camera_name, gray.cols, gray.rows, true);
      request_.camera_path.clear();
      request_.camera_name.clear();
    }
    InterruptibleCall call;
    try {
      py::gil_scoped_release release;  // learning runs on the library's threads
      std::lock_guard<std::mutex> lock(mutex_);
      withKeywords([&] {
        // Set up on the first frame; later ones place the same tracker again.
        if (!session_) {
          TrackRequest r = request_;
          r.corners = c;
          session_ = std::make_unique<TrackSession>(TrackSetup(std::move(r), "", gray.size()));
        }
        session_->initialize(gray, c);
        scale_ = scale;
        depth_ = image.depth();
        return 0;
      });
    } catch (const Interrupted&) {
      call.raiseIfInterrupted();
      throw;
    }
    warnOnFewerPoints();
  }

  TrackResult track(const py::object& frame) {
    py::object keep;
    const cv::Mat image = frameImage(frame, keep, "frame");
    TrackSession::Step step;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      if (!initialized()) throw std::logic_error("tracker: initialize(frame, corners) before track()");
      if (image.depth() != depth_)
        throw py::value_error("frame: its dtype is " + dtypeName(image.depth()) + ", the first frame's " +
                              dtypeName(depth_) + " (frames are scaled to 8 bits alike)");
      const cv::Mat gray = scale_.apply(image);
      step = withKeywords([&] { return session_->track(gray); });
    }
    TrackResult r;
    r.corners = toArray(step.track.corners);
    r.ok = step.track.ok();
    r.correlation = step.track.correlation;
    r.ms = step.ms;
    r.iterations = step.track.iterations;
    r.reason = step.track.reason;
    if (step.cMo) r.pose = toArray(*step.cMo);
    return r;
  }

  void save(const std::string& path) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!initialized()) throw std::logic_error("tracker: nothing learned yet");
    try {
      saveTrackerModel(path, model());
    } catch (const std::runtime_error& e) {
      raiseOSError(e.what());
    }
  }

  const TrackerModel& model() const {
    if (!initialized()) throw std::logic_error("tracker: no model before initialize()");
    return session_->hyperplane()->model();
  }
  bool initialized() const { return session_ && session_->initialized(); }

 private:
  // points=400 on a 3:2 template learns 390 (a 24 x 16 grid), fewer where
  // the template leaves the frame: a learned tracker says so (UserWarning).
  void warnOnFewerPoints() const {
    if (request_.model) return;  // a loaded model has the points it was learned with
    const TrackerModel& m = model();
    if (static_cast<int>(m.points.size()) == request_.learn.points) return;
    const std::string why = m.config.layout == SampleLayout::Grid
                                ? "the grid of nx x ny points closest to it on a " +
                                      std::to_string(m.config.template_width) + " x " +
                                      std::to_string(m.config.template_height) +
                                      " px template, less those outside the frame"
                                : "those outside the frame are dropped";
    const std::string msg = "points=" + std::to_string(request_.learn.points) + ": the tracker learned " +
                            std::to_string(m.points.size()) + " sample points (" + why + "); Tracker.points says so";
    if (PyErr_WarnEx(PyExc_UserWarning, msg.c_str(), 1) != 0) throw py::error_already_set();
  }

  TrackRequest request_;
  std::unique_ptr<TrackSession> session_;
  GrayScale scale_;  // of the first frame
  int depth_ = CV_8U;
  std::mutex mutex_;
};

std::unique_ptr<Tracker> learnedTracker(const py::object& frame, const py::object& corners, int points,
                                        const std::string& warp, bool refine, const std::string& layout, bool normalize,
                                        const std::optional<std::vector<double>>& ranges, int samples,
                                        std::uint64_t seed, int threads, int iterations, double min_correlation,
                                        bool constant_velocity, const py::object& camera,
                                        const std::string& camera_name, const py::object& target_size, bool progress) {
  TrackRequest r;
  TrackerLearnOptions& learn = r.learn;
  learn.warp = warpTypeFromString(warp);
  learn.layout = sampleLayoutFromString(layout);
  learn.points = points;
  learn.normalize = normalize;
  if (ranges) learn.ranges = *ranges;
  learn.samples_per_level = samples;
  learn.seed = seed;
  learn.threads = threads;
  learn.progress = progress;
  setTracking(r, refine, iterations, min_correlation, constant_velocity);
  setGeometry(r, camera, camera_name, target_size);
  auto t = std::make_unique<Tracker>(std::move(r));
  t->initialize(frame, corners);
  return t;
}

std::unique_ptr<Tracker> loadedTracker(const std::string& path, const py::object& frame, const py::object& corners,
                                       bool refine, int iterations, double min_correlation, bool constant_velocity,
                                       const py::object& camera, const std::string& camera_name,
                                       const py::object& target_size) {
  TrackRequest r;
  try {
    py::gil_scoped_release release;
    r.model = std::make_shared<const TrackerModel>(loadTrackerModel(path));
  } catch (const std::runtime_error& e) {
    raiseReadError(path, e.what());
  }
  r.model_path = path;
  // The model says how it was learned; a pose model keeps its camera and
  // target size unless others are given (they must then be the same).
  r.learn = r.model->config;
  setTracking(r, refine, iterations, min_correlation, constant_velocity);
  setGeometry(r, camera, camera_name, target_size);
  if (r.learn.warp == WarpType::Pose) {
    if (!r.camera && r.camera_path.empty()) r.camera = CalibratedCamera(r.learn.camera);
    if (!r.target_size) r.target_size = std::array<double, 2>{r.learn.target_width_m, r.learn.target_height_m};
  }
  auto t = std::make_unique<Tracker>(std::move(r));
  if (frame.is_none() != corners.is_none()) throw py::value_error("give both frame and corners, or neither");
  if (!frame.is_none()) t->initialize(frame, corners);
  return t;
}
// Frames of a video, image pattern, sequence folder or camera, as invjac-track reads them.
class Frames {
 public:
  Frames(const std::string& spec, int start_frame) {
    if (start_frame < -1) throw py::value_error("start_frame must be >= 0 (-1: the source's first frame)");
    try {
      source_ = std::make_unique<FrameSource>(spec, start_frame);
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
  int length() const {
    const int n = source_->frameCount();
    if (n < 0) throw py::type_error(source_->description() + " has no known length (a camera, or a video without a frame count)");
    return n;
  }
  py::object fps() const {
    const double f = source_->fps();
    return f > 0 ? py::object(py::float_(f)) : py::object(py::none());
  }
  py::tuple size() const { return py::make_tuple(source_->size().width, source_->size().height); }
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
  // The keywords' defaults are the library's.
  const TrackerLearnOptions learn;
  const TrackOptions track;
  py::class_<TrackResult>(m, "TrackResult", "The outcome of Tracker.track() on one frame.")
      .def_readonly("corners", &TrackResult::corners,
                    "4 x 2 float64 corners TL, TR, BR, BL in the frame's pixels (the last good ones when lost)")
      .def_property_readonly("status", &TrackResult::status, "'ok' or 'lost'")
      .def_readonly("ok", &TrackResult::ok, "True when the frame is tracked (status == 'ok')")
      .def_readonly("correlation", &TrackResult::correlation,
                    "normalised cross-correlation of the samples with the template, in [-1, 1]")
      .def_readonly("ms", &TrackResult::ms, "milliseconds spent in the C++ track() call")
      .def_readonly("iterations", &TrackResult::iterations, "predictor iterations spent")
      .def_readonly("reason", &TrackResult::reason, "why the frame is lost ('' when ok)")
      .def_readonly("pose", &TrackResult::pose,
                    "4 x 4 cMo (target in camera frame, metres) when the tracker has a camera and target size, "
                    "else None")
      .def("__repr__", [](const TrackResult& r) {
        return "TrackResult(status='" + r.status() + "', correlation=" + std::to_string(r.correlation) +
               ", ms=" + std::to_string(r.ms) + ")";
      });

  py::class_<Tracker>(m, "Tracker",
                      "Hyperplane template tracker (learned J⊕ cascade), as invjac-track. Tracker(frame, corners, "
                      "...) learns on the frame; Tracker.load(path) reads a model saved by save() or invjac-track "
                      "--save-model. Frames are NumPy arrays: uint8, uint16 or float32/float64 gray or BGR, "
                      "scaled to 8 bits as the first frame is (docs/design.md); every frame must have the first "
                      "one's size and dtype (ValueError otherwise).")
      .def(py::init(&learnedTracker), py::arg("frame"), py::arg("corners"), py::arg("points") = learn.points,
           py::arg("warp") = toString(learn.warp), py::arg("refine") = track.refine,
           py::arg("layout") = toString(learn.layout), py::arg("normalize") = learn.normalize,
           py::arg("ranges") = py::none(), py::arg("samples") = learn.samples_per_level, py::arg("seed") = learn.seed,
           py::arg("threads") = learn.threads, py::arg("iterations") = track.cascade.iterations,
           py::arg("min_correlation") = track.loss.min_correlation,
           py::arg("constant_velocity") = track.constant_velocity, py::arg("camera") = py::none(),
           py::arg("camera_name") = "", py::arg("target_size") = py::none(), py::arg("progress") = learn.progress,
           "Learns on `frame` inside `corners` (4 x 2 pixels, TL, TR, BR, BL), as invjac-track's options do.\n\n"
           "points: sample points on the template, at least 9 (the grid layout takes the nx x ny grid closest "
           "to it, e.g. 390 for 400 on a 3:2 template, and drops points outside the frame: a UserWarning says "
           "so, Tracker.points has the count); warp: 'homography' (8 DOF) or 'pose' (6 DOF, needs camera and "
           "target_size); refine: Ceres photometric refinement after the cascade (homography only); layout: "
           "'grid' or 'gradient'; normalize: zero-mean unit-norm features; ranges: the cascade's perturbation "
           "half-ranges as fractions of the template size, coarse to fine (None: 0.25, 0.12, 0.06, 0.03); "
           "samples: learning perturbations per level (0: 3 x points); seed: of the learning's random "
           "perturbations; threads: learning threads (0: all cores); iterations: predictor iterations per "
           "cascade level, in [1, 1000]; min_correlation: below it a frame is lost, in [-1, 1]; "
           "constant_velocity: predict from the last motion; camera: a Camera, CalibratedCamera or a "
           "calibration file path (read on the first frame, its size choosing the camera); camera_name: the "
           "camera in a ViSP file of several; target_size: (width_m, height_m) in metres; progress: learning "
           "progress on stderr. With a camera and target size every TrackResult carries the pose.")
      .def_static("load", &loadedTracker, py::arg("path"), py::arg("frame") = py::none(),
                  py::arg("corners") = py::none(), py::arg("refine") = track.refine,
                  py::arg("iterations") = track.cascade.iterations,
                  py::arg("min_correlation") = track.loss.min_correlation,
                  py::arg("constant_velocity") = track.constant_velocity, py::arg("camera") = py::none(),
                  py::arg("camera_name") = "", py::arg("target_size") = py::none(),
                  "Loads a model file (OSError when it cannot be read); with frame and corners it is placed at "
                  "once, otherwise call initialize(). A pose model keeps its camera and target size unless "
                  "others are given. The other keywords are Tracker()'s.")
      .def("initialize", &Tracker::initialize, py::arg("frame"), py::arg("corners"),
           "Places the tracker on a frame (a learned tracker learns again there; a loaded one only places its model).")
      .def("track", &Tracker::track, py::arg("frame"),
           "Tracks the next frame from the previous estimate and returns a TrackResult; a frame of another size "
           "or dtype than the first is a ValueError (as invjac-track refuses it), not a lost frame.")
      .def("save", &Tracker::save, py::arg("path"), "Writes the learned model to `path` (atomically; OSError on failure).")
      .def_property_readonly("warp", [](const Tracker& t) { return toString(t.model().config.warp); },
                             "'homography' or 'pose'")
      .def_property_readonly("points", [](const Tracker& t) { return t.model().points.size(); },
                             "sample points on the template (may be fewer than points= asked for)")
      .def_property_readonly("learn_ms", [](const Tracker& t) { return t.model().learn_ms; },
                             "milliseconds the learning took")
      .def_property_readonly("template_size", [](const Tracker& t) {
        return py::make_tuple(t.model().config.template_width, t.model().config.template_height);
      }, "(width, height) of the template in reference pixels");

  py::class_<Frames>(m, "FrameSource",
                     "Gray uint8 frames of a video, an image pattern (frames/%04d.png), a sequence folder or a "
                     "camera index, read as invjac-track reads them (16-bit and float frames scaled to 8 bits as "
                     "the first one). Iterable; len() is the number of frames (TypeError for a camera), fps the "
                     "video's frame rate (None when unknown).")
      .def(py::init<const std::string&, int>(), py::arg("spec"), py::arg("start_frame") = -1,
           "spec: a video file, an image pattern with one %d or %0Nd, a sequence folder or a camera index; "
           "start_frame: the first frame's number (an image's number for patterns and folders; videos skip that "
           "many frames), -1: the source's first frame (0 or 1 for a pattern). OSError when it cannot be opened.")
      .def("__iter__", [](Frames& f) -> Frames& { return f; }, "The source itself (frames are read once).")
      .def("__next__", &Frames::next, "The next frame (H x W uint8); StopIteration at the end, OSError for an unreadable one.")
      .def("__len__", &Frames::length,
           "Frames from the first to the end (an image pattern's consecutive numbered files, a video's frame "
           "count as its container reports it); TypeError when unknown (a camera).")
      .def_property_readonly("fps", &Frames::fps, "frames per second of a video or camera; None when unknown (images)")
      .def_property_readonly("size", &Frames::size, "(width, height) of the frames in pixels")
      .def_property_readonly("index", &Frames::index,
                             "number of the frame read last (an image's file number; position in a video from 0)")
      .def_property_readonly("sequence_folder", &Frames::folder, "the sequence folder ('' for other sources)");

  m.def("read_track", &readTrack, py::arg("path"),
        "Reads a track or ground-truth CSV: (frames (N,) int, corners (N, 4, 2) float64 pixels, ok (N,) bool). "
        "OSError when it cannot be read, ValueError when malformed.");
}

}  // namespace invjac::python
