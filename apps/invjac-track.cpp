// invjac-track: track a planar template through a video, an image pattern, a
// sequence folder or a camera, with the learned hyperplane tracker or a
// baseline (docs/design.md, "Command lines"). The set-up (corners, ground
// truth, camera, target size, model) is the library's TrackSetup; this file
// parses the command line and prints.
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <new>
#include <optional>
#include <utility>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_checks.hpp"
#include "track_gui.hpp"

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/field_names.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/output_path.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/scene/sequence.hpp"
#include "invjac/track/corner_file.hpp"
#include "invjac/track/model_io.hpp"
#include "invjac/track/overlay.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/summary_io.hpp"
#include "invjac/track/track_setup.hpp"
#include "invjac/track/undistorting_tracker.hpp"

namespace fs = std::filesystem;
using namespace invjac;

namespace {

// The library names the fields of its options; this tool's users know them by their flags.
const FieldNames kFlags = {
    {"TrackRequest::corners", "--init"},
    {"TrackRequest::corner_file", "--init-file"},
    {"TrackRequest::ground_truth_path", "--gt"},
    {"TrackRequest::camera_path", "--camera"},
    {"TrackRequest::camera", "--camera"},
    {"TrackRequest::camera_name", "--camera-name"},
    {"TrackRequest::target_size", "--target-size"},
    {"TrackRequest::model_path", "--model"},
    {"TrackRequest::method", "--method"},
    {"TrackerLearnOptions::warp", "--warp"},
    {"TrackerLearnOptions::layout", "--layout"},
    {"TrackerLearnOptions::points", "--points"},
    {"TrackerLearnOptions::normalize", "--no-normalize"},
    {"TrackerLearnOptions::ranges", "--ranges"},
    {"TrackerLearnOptions::samples_per_level", "--samples"},
    {"TrackerLearnOptions::seed", "--seed"},
    {"TrackerLearnOptions::threads", "--threads"},
    {"TrackOptions::refine", "--refine"},
    {"TrackOptions::align", "--no-align"},
    {"TrackOptions::constant_velocity", "--constant-velocity"},
    {"CascadeOptions::iterations", "--iterations"},
    {"LossOptions::min_correlation", "--min-correlation"},
    {"TrackOptions::min_template_constraint", "--min-template-constraint"},
};

std::vector<double> parseNumbers(const std::string& text, const std::string& what) {
  if (text.empty() || text.front() == ',' || text.back() == ',')
    throw std::invalid_argument(what + " \"" + text + "\": an empty number");
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::invalid_argument(what + ": \"" + item + "\" is not a number");
    }
  }
  return v;
}

// Times the wrapped tracker's track() for --show (the loop's own timing
// stays in the summary).
class TimedTracker : public FrameTracker {
 public:
  explicit TimedTracker(FrameTracker& t) : t_(t) {}
  std::string method() const override { return t_.method(); }
  void initialize(const cv::Mat& frame, const Corners& corners) override { t_.initialize(frame, corners); }
  TrackStep track(const cv::Mat& frame) override {
    const Stopwatch w;
    TrackStep s = t_.track(frame);
    last_ms = w.ms();
    return s;
  }
  double initializeMs() const override { return t_.initializeMs(); }
  double last_ms = 0;

 private:
  FrameTracker& t_;
};

// The options bound straight to the library's structs: their defaults are the structs'.
struct Args {
  TrackRequest request;
  std::string input, init, output, overlay, save_model, target_size, ranges;
  std::string warp = toString(request.learn.warp), method = toString(request.method),
              layout = toString(request.learn.layout);
  bool select = false, show = false, no_align = !request.track.align, json = false,
       no_normalize = !request.learn.normalize, quiet = false;
  TrackRunOptions run;
  int start_frame = -1;
};

void addInputOptions(CLI::App& app, Args& a) {
  TrackRequest& r = a.request;
  app.add_option("--input", a.input, "video file, image pattern (frames/%04d.png), sequence folder or camera index")
      ->required()
      ->type_name("SOURCE");
  auto* init = app.add_option("--init", a.init,
                              "corners of the first frame, TL,TR,BR,BL: x0,y0,x1,y1,x2,y2,x3,y3 (commas, semicolons "
                              "or spaces between them), each x in [-0.5, W-0.5], y in [-0.5, H-0.5] (pixel centres at "
                              "integers); default: the sequence's ground truth")
                   ->type_name("CORNERS");
  auto* init_file = app.add_option("--init-file", r.corner_file,
                                   "read the corners from a file: a line x0,y0,...,y3 or a track/ground-truth CSV "
                                   "(its first frame's row; none: --init or --select)")
                        ->type_name("FILE");
  auto* select = app.add_flag("--select", a.select,
                              "choose the corners on the first frame with the mouse (needs a display); prints the "
                              "--init string to repeat the run");
  init->excludes(init_file)->excludes(select);
  init_file->excludes(select);
  app.add_option("--gt", r.ground_truth_path, "ground-truth CSV (default for a sequence folder: its groundtruth.csv)")
      ->type_name("FILE");
  app.add_option("--camera", r.camera_path,
                 "camera calibration, read by content: invjac camera.json, OpenCV FileStorage YAML/XML/JSON, ROS "
                 "camera_info YAML or ViSP XML; a lens with distortion is undistorted (pose warp; default for a "
                 "sequence folder: its camera.json). With a corner track, given with or without --target-size: the "
                 "track file also gets the pose per frame")
      ->type_name("FILE");
  app.add_option("--camera-name", r.camera_name,
                 "the camera's name in a --camera file of several cameras (ViSP); default: the only one of the "
                 "frames' size")
      ->type_name("NAME");
  app.add_option("--target-size", a.target_size,
                 "W_M,H_M target size in metres, both > 0 (pose warp; default: the sequence's target.json)")
      ->type_name("W_M,H_M");
  app.add_option("--model", r.model_path, "load a learned model instead of learning (none: learn on the first frame)")->type_name("FILE");
  app.add_option("--start-frame", a.start_frame,
                 "learn on and track from this frame number, in [0, 10^9] (the file's number for images; default: "
                 "the source's first, 0 or 1 for images)")
      ->check(CLI::Range(0, 1000000000))
      ->type_name("N")
      ->default_str("first");  // not the internal -1, which is outside the range
  app.add_option("--max-frames", a.run.max_frames, "stop after this many frames, in [0, 10^9] (0: all)")
      ->check(CLI::Range(0, 1000000000))
      ->type_name("N");
}

void addOutputOptions(CLI::App& app, Args& a) {
  app.add_flag("--show", a.show, "live window with the track, status and frame time (needs a display), played at "
                                 "the input's frame rate (30 for images); space pauses, f toggles full speed, q/Esc "
                                 "stops and still writes the outputs");
  app.add_option("--output", a.output, "track CSV to write ('-' or /dev/stdout: the standard output)")
      ->required()
      ->type_name("FILE");
  app.add_option("--overlay", a.overlay,
                 "overlay video (.mp4/.avi/.mkv/.mov, at the input's frame rate) or directory of PNG frames (none: no overlay)")
      ->type_name("FILE|DIR");
  app.add_option("--save-model", a.save_model, "save the learned model (none: not saved)")->type_name("FILE");
  app.add_flag("--json", a.json, "print a JSON summary as the last thing on stdout");
  app.add_flag("--quiet", a.quiet, "no progress on stderr");
}

void addMethodOptions(CLI::App& app, Args& a) {
  TrackerLearnOptions& l = a.request.learn;
  TrackOptions& t = a.request.track;
  app.add_option("--warp", a.warp, "homography (8 corner displacements) or pose (6-DOF; needs --camera and --target-size)")
      ->check(CLI::IsMember({"homography", "pose"}))
      ->type_name("WARP");
  app.add_option("--method", a.method, "invjac, lk-ceres or ecc")
      ->check(CLI::IsMember(trackMethodNames()))
      ->type_name("METHOD");
  app.add_flag("--refine", t.refine, "Ceres photometric refinement after the cascade (homography)");
  app.add_flag("--no-align", a.no_align, "skip the final inverse-compositional alignment after the cascade");
  app.add_option("--points", l.points,
                 "sample points on the template, at least 9 (learning holds points x samples doubles, at most 2 GB)")
      ->type_name("N");
  app.add_option("--layout", a.layout, "grid or gradient sample layout")
      ->check(CLI::IsMember({"grid", "gradient"}))
      ->type_name("LAYOUT");
  app.add_flag("--no-normalize", a.no_normalize, "use raw gray levels (no zero-mean unit-variance normalisation)");
  std::ostringstream default_ranges;
  for (double r : l.ranges) default_ranges << (default_ranges.tellp() > 0 ? "," : "") << r;
  app.add_option("--ranges", a.ranges,
                 "cascade ranges as fractions of the template size, each in (0, 1), coarse to fine (default " +
                     default_ranges.str() + ")")
      ->type_name("R,...");
  app.add_option("--samples", l.samples_per_level, "learning perturbations per level, >= 0 (0: 3 x points)")
      ->type_name("N");
  app.add_option("--iterations", t.cascade.iterations, "predictor iterations per cascade level, in [1, 1000]")
      ->type_name("N");
  app.add_option("--min-correlation", t.loss.min_correlation, "NCC in [-1, 1] below which a frame is lost")
      ->type_name("NCC");
  app.add_option("--min-template-constraint", t.min_template_constraint,
                 "refuse a template whose texture fixes its corners less than this (gray-level change in standard "
                 "deviations per px of corner motion, in [0, 10]; 0: no check)")
      ->type_name("C")
      ->capture_default_str();
  app.add_flag("--constant-velocity", t.constant_velocity, "start each frame from a constant-velocity prediction");
  app.add_option("--seed", l.seed, "learning seed, an integer in [0, 2^64-1]")
      ->check(invjac::cli::nonNegativeInteger())
      ->type_name("SEED");
  app.add_option("--threads", l.threads, "learning threads in [0, 1024] (0: all cores)")->type_name("N");
}

ExplicitLearnOptions givenLearnOptions(const CLI::App& app) {
  ExplicitLearnOptions given;
  given.points = app.count("--points") > 0;
  given.layout = app.count("--layout") > 0;
  given.normalize = app.count("--no-normalize") > 0;
  given.ranges = app.count("--ranges") > 0;
  given.samples = app.count("--samples") > 0;
  given.seed = app.count("--seed") > 0;
  return given;
}

// What the flags that are not bound to a field say, in the request.
void completeRequest(Args& a, const CLI::App& app) {
  TrackRequest& r = a.request;
  r.method = trackMethodFromString(a.method);
  r.learn.warp = warpTypeFromString(a.warp);
  r.learn.layout = sampleLayoutFromString(a.layout);
  r.learn.normalize = !a.no_normalize;
  if (!a.ranges.empty()) r.learn.ranges = parseNumbers(a.ranges, "--ranges");
  r.learn.progress = !a.quiet;
  r.track.align = !a.no_align;
  r.given = givenLearnOptions(app);
  if (!a.init.empty()) r.corners = parseCorners(a.init);
  if (!a.target_size.empty()) {
    const auto v = parseNumbers(a.target_size, "--target-size");
    if (v.size() != 2) throw std::invalid_argument("--target-size expects W_M,H_M");
    r.target_size = {v[0], v[1]};
  }
  if (r.method != TrackMethod::Hyperplane && !a.save_model.empty())
    throw std::invalid_argument("--model, --save-model and --refine apply to --method invjac only");
  r.validate();
}

// Fail before learning rather than when the track is written: every output
// checked (path, directory, extension) and none of them an input.
void checkArgs(const Args& a, const CLI::App& app) {
  if (a.select) gui::requireDisplay("--select");
  if (a.show) gui::requireDisplay("--show");
  OutputPlan plan;
  FrameSource::addInputs(plan, "input", a.input);
  const TrackRequest& r = a.request;
  plan.input("ground truth (--gt)", r.ground_truth_path);
  plan.input("corner file (--init-file)", r.corner_file);
  plan.input("camera file (--camera)", r.camera_path);
  plan.input("model (--model)", r.model_path);
  plan.output("--output", a.output);
  if (OverlayWriter::isVideoPath(a.overlay)) plan.output("--overlay", a.overlay);
  else plan.outputFolder("--overlay", a.overlay);
  plan.output("--save-model", a.save_model);
  plan.check();
  checkOutputFile("--output", a.output);
  if (app.count("--overlay")) OverlayWriter::checkTarget("--overlay", a.overlay);
  if (app.count("--save-model")) checkOutputFile("--save-model", a.save_model);
}

// The first frame, for --select (a second reader: the tracking loop reads the source from its start).
cv::Mat firstFrame(const std::string& input, int start_frame) {
  FrameSource first(input, start_frame);
  cv::Mat frame;
  if (!first.read(frame)) throw std::runtime_error("frame source: " + input + " holds no frame");
  return frame;
}

std::string initString(const Corners& c) {
  std::ostringstream os;
  for (std::size_t i = 0; i < 4; ++i) os << (i ? "," : "") << c[i].x() << "," << c[i].y();
  return os.str();
}

// --select: the corners chosen on the first frame, printed on stdout so the
// run can be repeated without the mouse. Done before the tracking loop opens
// its source (a camera cannot be opened twice at once).
Corners selectedCorners(const std::string& input, int start_frame) {
  const Corners c = gui::selectCorners(firstFrame(input, start_frame));
  std::printf("selected corners: --init %s\n", initString(c).c_str());
  std::fflush(stdout);
  return c;
}

void printSummary(std::FILE* out, const TrackSummary& s, const std::string& output) {
  std::fprintf(out, "method %s: %d frames, %d lost", s.method.c_str(), s.frames, s.lost_frames);
  if (s.first_lost_frame >= 0) std::fprintf(out, " (first at frame %d)", s.first_lost_frame);
  if (s.unreadable_frames > 0) std::fprintf(out, ", %d unreadable", s.unreadable_frames);
  std::fprintf(out, "\nlearning %.1f ms; tracking %.4f ms/frame mean, %.4f median\n", s.learn_ms, s.ms_per_frame_mean,
              s.ms_per_frame_median);
  if (s.has_gt && s.gt_frames == 0)
    std::fprintf(out, "corner error: no frame to compare (no ground-truth row matches a tracked frame)\n");
  else if (s.has_gt)
    std::fprintf(out,
                 "corner error: mean %.3f px, median %.3f px, max %.3f px; %.1f %% of %d frames under 5 px; %d "
                 "reported ok while over 5 px off\n",
                 s.corner_error_mean_px, s.corner_error_median_px, s.corner_error_max_px, 100.0 * s.share_under_5px,
                 s.gt_frames, s.silent_failures);
  if (s.frames == 0)
    std::fprintf(out, "no track written\n");
  else
    std::fprintf(out, "track written to %s\n", isStdoutPath(output) ? "the standard output" : output.c_str());
}

// What a run did, for printing.
struct Outcome {
  TrackSummary summary;
  std::vector<TrackRow> rows;
  bool stopped_by_user = false;
};

// The tracking loop with the overlay, the live window and --save-model.
Outcome track(const Args& a, FrameSource& source, const TrackSetup& setup) {
  const std::unique_ptr<FrameTracker> inner = setup.makeTracker();
  const HyperplaneTracker* hyper = hyperplaneOf(*inner);
  TimedTracker tracker(*inner);
  std::unique_ptr<gui::LiveView> live;
  if (a.show) live = std::make_unique<gui::LiveView>(source.fps());
  Outcome o;
  // Opened at the first tracked frame, so a run that fails at initialisation
  // (bad corners, textureless template) leaves no overlay behind.
  std::unique_ptr<OverlayWriter> overlay_writer;
  TrackRunOptions ropts = a.run;
  ropts.output = a.output;
  ropts.progress = !a.quiet;
  ropts.pose = setup.cornerPose() ? &*setup.cornerPose() : nullptr;
  // With a camera, the overlay draws the pose (the pose warp's own: its track file has corners only).
  std::optional<OverlayGeometry> geometry;
  if (setup.camera() && setup.targetSize())
    geometry = OverlayGeometry{*setup.camera(), (*setup.targetSize())[0], (*setup.targetSize())[1]};
  bool saved = false;
  ropts.on_frame = [&](const cv::Mat& frame, const TrackRow& track_row, const TrackRow* g) {
    if (!saved && hyper && !a.save_model.empty()) {  // right after learning, before any tracking
      saveTrackerModel(a.save_model, hyper->model());
      saved = true;
    }
    TrackRow row = track_row;
    if (hyper && hyper->model().config.warp == WarpType::Pose) row.cMo = hyper->state().cMo;
    // The input's frame rate (30 when it has none: image sequences).
    if (!a.overlay.empty() && !overlay_writer) {
      overlay_writer = std::make_unique<OverlayWriter>(a.overlay, source.fps() > 0 ? source.fps() : 30.0);
      if (geometry) overlay_writer->setGeometry(*geometry);
    }
    if (overlay_writer) overlay_writer->write(frame, row, g);
    if (live && !o.stopped_by_user &&
        !live->update(frame, row, g, row.frame == 0 ? 0.0 : tracker.last_ms, geometry ? &*geometry : nullptr)) {
      // q/Esc: the loop stops as on Ctrl-C and writes the frames so far.
      o.stopped_by_user = true;
      requestInterrupt(SIGINT);
    }
  };
  const auto& gt = setup.groundTruth();
  try {
    o.summary = runTracking(source, tracker, setup.initialCorners(), gt ? &*gt : nullptr, ropts, &o.rows);
  } catch (const Interrupted& e) {
    // Stopped while learning: no track and no overlay, but the summary (and
    // --json) still says what happened, as `timeout -s INT` users expect.
    std::fprintf(stderr, "invjac-track: %s before the first frame was tracked; nothing written\n", e.what());
    overlay_writer.reset();
    o.summary.method = tracker.method();
    o.summary.interrupted = true;
    o.summary.has_gt = gt.has_value();
  }
  live.reset();
  if (o.stopped_by_user) {
    clearInterrupt();
    o.summary.interrupted = false;
    std::fprintf(stderr, "invjac-track: stopped from the window after %d frames\n", o.summary.frames);
  }
  if (overlay_writer) overlay_writer->finish();  // the video replaces the previous one only now
  return o;
}

// The summary, the pose error against poses.csv and the --json object.
void printOutcome(const Args& a, const TrackSetup& setup, const std::string& folder, const Outcome& o) {
  // A pose track of a sequence folder with poses.csv: its pose error.
  std::optional<PoseTrackError> pose_error;
  if (setup.cornerPose() && !o.rows.empty() && !folder.empty() && fs::exists(fs::path(folder) / "poses.csv"))
    pose_error = comparePoses(o.rows, readPosesCsv((fs::path(folder) / "poses.csv").string()));
  // With the track on the standard output, everything else goes to stderr.
  std::FILE* out = isStdoutPath(a.output) ? stderr : stdout;
  printSummary(out, o.summary, a.output);
  if (pose_error)
    std::fprintf(out,
                 "pose error (poses.csv): translation mean %.4f m, max %.4f m; rotation mean %.3f deg, max %.3f deg; "
                 "%d frames without a pose\n",
                 pose_error->translation_mean_m, pose_error->translation_max_m, pose_error->rotation_mean_deg,
                 pose_error->rotation_max_deg, pose_error->without_pose);
  if (!a.json) return;
  nlohmann::json j = toJson(o.summary);
  j["warp"] = a.warp;
  j["refine"] = a.request.track.refine;
  if (a.show) j["stopped_by_user"] = o.stopped_by_user;
  j["pose_columns"] = setup.cornerPose().has_value();
  if (pose_error) {
    j["pose_error_translation_mean_m"] = pose_error->translation_mean_m;
    j["pose_error_translation_max_m"] = pose_error->translation_max_m;
    j["pose_error_rotation_mean_deg"] = pose_error->rotation_mean_deg;
    j["pose_error_rotation_max_deg"] = pose_error->rotation_max_deg;
    j["frames_without_pose"] = pose_error->without_pose;
  }
  std::fprintf(out, "%s\n", j.dump(2).c_str());
}

int run(int argc, char** argv) {
  CLI::App app{"Track a planar template with learned inverse Jacobians (hyperplane tracker) or a baseline."};
  invjac::cli::standardOptions(app, "invjac-track");
  // --help shows every default ("=VALUE" after the type).
  Args a;
  addInputOptions(app, a);
  addOutputOptions(app, a);
  addMethodOptions(app, a);
  CLI11_PARSE(app, argc, argv);
  if (a.quiet) Progress::setEnabled(false);
  // Given but empty: a mistake, not "use the default".
  for (const char* o : {"--init", "--init-file", "--gt", "--camera", "--target-size", "--model", "--ranges"})
    if (app.count(o) && app[o]->as<std::string>().empty()) throw std::invalid_argument(std::string(o) + " \"\": empty value");
  completeRequest(a, app);
  checkArgs(a, app);

  if (a.select) a.request.corners = selectedCorners(a.input, a.start_frame);
  FrameSource source(a.input, a.start_frame);
  const std::string folder = source.sequenceFolder();
  const TrackSetup setup(a.request, folder, source.size(), source.firstIndex());
  for (const std::string& w : setup.warnings())
    std::fprintf(stderr, "invjac-track: warning: %s\n", renameFields(w, kFlags).c_str());
  const Outcome o = track(a, source, setup);
  printOutcome(a, setup, folder, o);
  if (o.summary.interrupted) {
    if (o.summary.frames > 0)
      std::fprintf(stderr, "invjac-track: interrupted after %d frames; %s holds them\n", o.summary.frames,
                   a.output.c_str());
    return interruptExitCode();
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  installInterruptHandler();
  try {
    return finishStandardOutput("invjac-track", run(argc, argv));
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "invjac-track: %s before the first frame was tracked; nothing written\n", e.what());
    return interruptExitCode();
  } catch (const std::bad_alloc&) {
    // A memory limit (ulimit -v) below what the learning needs (points x samples values).
    std::fprintf(stderr, "invjac-track: error: out of memory; lower --points or --samples, or raise the memory limit\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "invjac-track: error: %s\n", renameFields(e.what(), kFlags).c_str());
    return 1;
  }
}
