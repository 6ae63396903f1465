// invjac-track: track a planar template through a video, an image pattern, a
// sequence folder or a camera, with the learned hyperplane tracker or a
// baseline (docs/design.md, "Command lines").
#include <CLI/CLI.hpp>

#include <array>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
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
#include "invjac/core/interrupt.hpp"
#include "invjac/core/output_path.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/geometry/camera_io.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/model_io.hpp"
#include "invjac/track/overlay.hpp"
#include "invjac/track/pose_from_corners.hpp"
#include "invjac/scene/sequence.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/sequence_defaults.hpp"
#include "invjac/track/summary_io.hpp"
#include "invjac/track/tracker.hpp"

namespace fs = std::filesystem;
using namespace invjac;

namespace {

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

// Corner text as people write it: commas, semicolons or blanks between the
// numbers ("10,20;30 40 ...") become the x0,y0,... form parseQuad reads.
std::string cornerText(const std::string& text) {
  std::string out, token;
  for (char c : text + " ") {
    if (c == ',' || c == ';' || std::isspace(static_cast<unsigned char>(c))) {
      if (!token.empty()) out += (out.empty() ? "" : ",") + token;
      token.clear();
    } else {
      token += c;
    }
  }
  return out;
}

// --init-file: the first non-blank line holding 8 corner numbers, or a track
// / ground-truth CSV (its frame-0 row, else its first row).
Corners cornersFromFile(const std::string& path) {
  std::string content;
  try {
    content = readText(path);
  } catch (const std::exception& e) {
    throw std::runtime_error("--init-file " + path + ": " + e.what());
  }
  if (content.rfind("\xEF\xBB\xBF", 0) == 0) content.erase(0, 3);  // the byte-order mark spreadsheet programs write
  std::istringstream in(content);
  std::string line;
  while (std::getline(in, line) && cornerText(line).empty()) {
  }
  if (cornerText(line).empty()) throw std::runtime_error("--init-file " + path + ": no corners in the file");
  if (cornerText(line).rfind("frame,", 0) == 0) {
    const std::vector<TrackRow> rows = readCornerTrack(path);
    if (rows.empty()) throw std::runtime_error("--init-file " + path + ": the track has no rows");
    if (const auto first = firstFrameCorners(rows)) return *first;
    return rows.front().corners;
  }
  std::string text = cornerText(line);
  // A headerless track row: frame, 8 numbers[, status].
  std::vector<std::string> fields;
  std::stringstream ss(text);
  for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
  if (fields.size() == 10 && (fields[9] == "ok" || fields[9] == "lost")) fields.pop_back();
  if (fields.size() == 9) fields.erase(fields.begin());
  text.clear();
  for (const auto& f : fields) text += (text.empty() ? "" : ",") + f;
  try {
    return parseQuad(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--init-file " + path + ": " + e.what());
  }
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

struct Args {
  std::string input, init, init_file, output, gt_path, overlay, warp_name = "homography", camera_path, target_size, model_path,
      save_model, method = "invjac", layout = "grid", ranges;
  bool select = false, show = false, refine = false, no_align = false, json = false, no_normalize = false,
       constant_velocity = false, quiet = false;
  int points = 400, samples = 0, threads = 0, max_frames = 0, iterations = 4, start_frame = -1;
  std::uint64_t seed = 1;
  double min_correlation = 0.75;
  ExplicitLearnOptions given;  // learning options set on the command line (checked against --model)
};

void addOptions(CLI::App& app, Args& a) {
  // --help shows every default ("=VALUE" after the type).
  app.option_defaults()->always_capture_default();
  app.set_version_flag("--version", std::string("invjac-track ") + INVJAC_VERSION);
  app.add_option("--input", a.input, "video file, image pattern (frames/%04d.png), sequence folder or camera index")
      ->required()
      ->type_name("SOURCE");
  auto* init = app.add_option("--init", a.init,
                              "corners of the first frame, TL,TR,BR,BL: x0,y0,x1,y1,x2,y2,x3,y3 (commas, semicolons "
                              "or spaces between them), each x in [-0.5, W-0.5], y in [-0.5, H-0.5] (pixel centres at "
                              "integers); default: the sequence's ground truth")
                   ->type_name("CORNERS");
  auto* init_file = app.add_option("--init-file", a.init_file,
                                   "read the corners from a file: a line x0,y0,...,y3 or a track/ground-truth CSV "
                                   "(its first frame's row)")
                        ->type_name("FILE");
  auto* select = app.add_flag("--select", a.select,
                              "choose the corners on the first frame with the mouse (needs a display); prints the "
                              "--init string to repeat the run");
  init->excludes(init_file)->excludes(select);
  init_file->excludes(select);
  app.add_flag("--show", a.show, "live window with the track, status and frame time (needs a display); q/Esc stops "
                                 "and still writes the outputs");
  app.add_option("--output", a.output, "track CSV to write ('-' or /dev/stdout: the standard output)")
      ->required()
      ->type_name("FILE");
  app.add_option("--gt", a.gt_path, "ground-truth CSV (default for a sequence folder: its groundtruth.csv)")
      ->type_name("FILE");
  app.add_option("--overlay", a.overlay,
                 "overlay video (.mp4/.avi/.mkv/.mov, at the input's frame rate) or directory of PNG frames")
      ->type_name("FILE|DIR");
  app.add_option("--warp", a.warp_name,
                 "homography (8 corner displacements) or pose (6-DOF; needs --camera and --target-size)")
      ->check(CLI::IsMember({"homography", "pose"}))
      ->type_name("WARP");
  app.add_option("--camera", a.camera_path,
                 "camera.json (pose warp; default for a sequence folder: its camera.json). With a corner track, "
                 "given with or without --target-size: the track file also gets the pose per frame")
      ->type_name("FILE");
  app.add_option("--target-size", a.target_size,
                 "W_M,H_M target size in metres, both > 0 (pose warp; default: the sequence's target.json)")
      ->type_name("W_M,H_M");
  app.add_option("--model", a.model_path, "load a learned model instead of learning")->type_name("FILE");
  app.add_option("--save-model", a.save_model, "save the learned model")->type_name("FILE");
  app.add_option("--method", a.method, "invjac, lk-ceres or ecc")
      ->check(CLI::IsMember({"invjac", "lk-ceres", "ecc"}))
      ->type_name("METHOD");
  app.add_flag("--refine", a.refine, "Ceres photometric refinement after the cascade (homography)");
  app.add_flag("--no-align", a.no_align, "skip the final inverse-compositional alignment after the cascade");
  app.add_option("--points", a.points, "sample points on the template, at least 9 (learning holds points x samples doubles, at most 2 GB)")->type_name("N");
  app.add_option("--layout", a.layout, "grid or gradient sample layout")
      ->check(CLI::IsMember({"grid", "gradient"}))
      ->type_name("LAYOUT");
  app.add_flag("--no-normalize", a.no_normalize, "use raw gray levels (no zero-mean unit-variance normalisation)");
  std::ostringstream default_ranges;
  for (double r : LearnConfig{}.ranges) default_ranges << (default_ranges.tellp() > 0 ? "," : "") << r;
  app.add_option("--ranges", a.ranges,
                 "cascade ranges as fractions of the template size, each in (0, 1), coarse to fine (default " +
                     default_ranges.str() + ")")
      ->type_name("R,...");
  app.add_option("--samples", a.samples, "learning perturbations per level, >= 0 (0: 3 x points)")->type_name("N");
  app.add_option("--iterations", a.iterations, "predictor iterations per cascade level, >= 1")->type_name("N");
  app.add_option("--min-correlation", a.min_correlation, "NCC in [-1, 1] below which a frame is lost")
      ->type_name("NCC");
  app.add_flag("--constant-velocity", a.constant_velocity, "start each frame from a constant-velocity prediction");
  app.add_option("--seed", a.seed, "learning seed, an integer in [0, 2^64-1]")
      ->check(invjac::cli::nonNegativeInteger())
      ->type_name("SEED");
  app.add_option("--threads", a.threads, "learning threads in [0, 1024] (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->type_name("N");
  app.add_option("--max-frames", a.max_frames, "stop after this many frames, in [0, 10^9] (0: all)")
      ->check(CLI::Range(0, 1000000000))
      ->type_name("N");
  app.add_option("--start-frame", a.start_frame,
                 "learn on and track from this frame number, in [0, 10^9] (the file's number for images; default: "
                 "the first)")
      ->check(CLI::Range(0, 1000000000))
      ->type_name("N");
  app.add_flag("--json", a.json, "print a JSON summary as the last thing on stdout");
  app.add_flag("--quiet", a.quiet, "no progress on stderr");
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

// Fail before learning rather than when the track is written: every output
// checked (path, directory, extension) and none of them an input.
void checkArgs(const Args& a, const CLI::App& app) {
  // CLI11's range checks let NaN through.
  if (!(a.min_correlation >= -1 && a.min_correlation <= 1))
    throw std::invalid_argument("--min-correlation must be in [-1, 1]");
  // Given but empty: a mistake, not "use the default".
  for (const char* o : {"--init", "--init-file", "--gt", "--camera", "--target-size", "--model", "--ranges"})
    if (app.count(o) && app[o]->as<std::string>().empty()) throw std::invalid_argument(std::string(o) + " \"\": empty value");
  if (a.select) gui::requireDisplay("--select");
  if (a.show) gui::requireDisplay("--show");
  OutputPlan plan;
  FrameSource::addInputs(plan, "input", a.input);
  plan.input("ground truth (--gt)", a.gt_path);
  plan.input("corner file (--init-file)", a.init_file);
  plan.input("camera file (--camera)", a.camera_path);
  plan.input("model (--model)", a.model_path);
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

Corners initialCorners(const Args& a, const std::optional<Corners>& selected,
                       const std::optional<std::vector<TrackRow>>& gt, int first_frame) {
  if (selected) return *selected;
  if (!a.init_file.empty()) return cornersFromFile(a.init_file);
  if (!a.init.empty()) return parseQuad(cornerText(a.init));
  if (gt)
    if (const auto first = firstFrameCorners(*gt, first_frame)) return *first;
  throw std::invalid_argument("--init is required (no ground truth row for frame " + std::to_string(first_frame) +
                              " to take the initial corners from)");
}

// The ground truth: --gt, else the sequence folder's. A broken default file
// does not stop a run given --init (a warning says it is not used).
std::optional<std::vector<TrackRow>> groundTruth(const Args& a, const std::string& folder) {
  const std::string path = a.gt_path.empty() ? sequenceGroundTruthPath(folder) : a.gt_path;
  if (path.empty()) return std::nullopt;
  try {
    return readCornerTrack(path);
  } catch (const std::exception& e) {
    if (!a.gt_path.empty() || (a.init.empty() && a.init_file.empty() && !a.select)) throw;
    std::fprintf(stderr, "invjac-track: warning: %s; tracking from --init without ground truth\n", e.what());
    return std::nullopt;
  }
}

// Camera and target size, from the options or the sequence folder; `what`
// names the feature that needs them in the error messages.
std::pair<PinholeCamera, std::array<double, 2>> poseGeometry(const Args& a, const std::string& folder,
                                                             const cv::Size& frame_size, const std::string& what) {
  const std::string camera_path = a.camera_path.empty() ? sequenceCameraPath(folder) : a.camera_path;
  if (camera_path.empty()) throw std::invalid_argument(what + " needs --camera camera.json");
  const PinholeCamera camera = loadCameraJson(camera_path);
  // Intrinsics are in pixels of one image size: another size would be used silently wrong.
  if (camera.width != frame_size.width || camera.height != frame_size.height)
    throw std::invalid_argument(camera_path + ": the camera is " + std::to_string(camera.width) + "x" +
                                std::to_string(camera.height) + " but the frames are " +
                                std::to_string(frame_size.width) + "x" + std::to_string(frame_size.height) +
                                "; calibrate at the frames' size or scale the intrinsics");
  std::array<double, 2> wh{};
  if (!a.target_size.empty()) {
    const auto v = parseNumbers(a.target_size, "--target-size");
    if (v.size() != 2) throw std::invalid_argument("--target-size expects W_M,H_M");
    wh = {v[0], v[1]};
  } else if (const auto from_folder = sequenceTargetSize(folder)) {
    wh = *from_folder;
  } else {
    throw std::invalid_argument(what + " needs --target-size W_M,H_M");
  }
  return {camera, wh};
}

// The pose warp's camera and target size.
void setPoseGeometry(const Args& a, const std::string& folder, const cv::Size& frame_size, LearnConfig& learn) {
  if (a.method != "invjac") throw std::invalid_argument("--warp pose is available with --method invjac only");
  const auto [camera, wh] = poseGeometry(a, folder, frame_size, "--warp pose");
  learn.camera = camera;
  learn.target_width_m = wh[0];
  learn.target_height_m = wh[1];
}

// A corner track (homography warp or a baseline) writes the pose per frame
// when --camera or --target-size is given (the other may come from the
// sequence folder).
std::optional<CornerPoseEstimator> poseOutput(const Args& a, const std::string& folder, const cv::Size& frame_size) {
  if (a.warp_name == "pose" || (a.camera_path.empty() && a.target_size.empty())) return std::nullopt;
  const auto [camera, wh] = poseGeometry(a, folder, frame_size, "the pose output");
  return CornerPoseEstimator(camera, wh[0], wh[1]);
}

LearnConfig learnConfig(const Args& a, const std::string& folder, const cv::Size& frame_size) {
  LearnConfig learn;
  learn.warp = warpTypeFromString(a.warp_name);
  learn.layout = sampleLayoutFromString(a.layout);
  learn.points = a.points;
  learn.normalize = !a.no_normalize;
  if (!a.ranges.empty()) learn.ranges = parseNumbers(a.ranges, "--ranges");
  learn.samples_per_level = a.samples;
  learn.seed = a.seed;
  learn.threads = a.threads;
  learn.progress = !a.quiet;
  if (learn.warp == WarpType::Pose) setPoseGeometry(a, folder, frame_size, learn);
  if (a.method != "invjac" && (!a.model_path.empty() || !a.save_model.empty() || a.refine))
    throw std::invalid_argument("--model, --save-model and --refine apply to --method invjac only");
  return learn;
}

// The hyperplane tracker, learned here or loaded from --model.
std::unique_ptr<HyperplaneTracker> hyperplaneTracker(const Args& a, const LearnConfig& learn) {
  TrackOptions topts;
  topts.refine = a.refine;
  topts.align = !a.no_align;
  topts.constant_velocity = a.constant_velocity;
  topts.iterations = a.iterations;
  topts.loss.min_correlation = a.min_correlation;
  if (a.model_path.empty()) return std::make_unique<HyperplaneTracker>(learn, topts);
  TrackerModel model = loadTrackerModel(a.model_path);
  const ModelFit fit = checkModelFits(model, learn, a.given);
  if (!fit.ok()) throw std::invalid_argument("--model " + a.model_path + ": " + fit.message);
  return std::make_unique<HyperplaneTracker>(std::move(model), topts);
}

std::unique_ptr<FrameTracker> baselineTracker(const Args& a) {
  BaselineOptions b;
  b.loss.min_correlation = a.min_correlation;
  if (a.method == "ecc") return std::make_unique<EccTracker>(b);
  return std::make_unique<LucasKanadeTracker>(b);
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

int run(int argc, char** argv) {
  CLI::App app{"Track a planar template with learned inverse Jacobians (hyperplane tracker) or a baseline."};
  Args a;
  addOptions(app, a);
  CLI11_PARSE(app, argc, argv);
  a.given = givenLearnOptions(app);
  if (a.quiet) Progress::setEnabled(false);
  checkArgs(a, app);

  std::optional<Corners> selected;
  if (a.select) selected = selectedCorners(a.input, a.start_frame);
  FrameSource source(a.input, a.start_frame);
  const std::string folder = source.sequenceFolder();
  const std::optional<std::vector<TrackRow>> gt = groundTruth(a, folder);
  const Corners init_corners = initialCorners(a, selected, gt, source.firstIndex());
  const LearnConfig learn = learnConfig(a, folder, source.size());
  const std::optional<CornerPoseEstimator> pose_output = poseOutput(a, folder, source.size());

  std::unique_ptr<FrameTracker> inner;
  HyperplaneTracker* hyper = nullptr;
  if (a.method == "invjac") {
    auto h = hyperplaneTracker(a, learn);
    hyper = h.get();
    inner = std::move(h);
  } else {
    inner = baselineTracker(a);
  }
  TimedTracker tracker(*inner);
  std::unique_ptr<gui::LiveView> live;
  if (a.show) live = std::make_unique<gui::LiveView>();
  bool stopped_by_user = false;

  // Opened at the first tracked frame, so a run that fails at initialisation
  // (bad corners, textureless template) leaves no overlay behind.
  std::unique_ptr<OverlayWriter> overlay_writer;
  TrackRunOptions ropts;
  ropts.output = a.output;
  ropts.max_frames = a.max_frames;
  ropts.progress = !a.quiet;
  ropts.pose = pose_output ? &*pose_output : nullptr;
  bool saved = false;
  ropts.on_frame = [&](const cv::Mat& frame, const TrackRow& row, const TrackRow* g) {
    if (!saved && hyper && !a.save_model.empty()) {  // right after learning, before any tracking
      saveTrackerModel(a.save_model, hyper->model());
      saved = true;
    }
    // The input's frame rate (30 when it has none: image sequences).
    if (!a.overlay.empty() && !overlay_writer)
      overlay_writer = std::make_unique<OverlayWriter>(a.overlay, source.fps() > 0 ? source.fps() : 30.0);
    if (overlay_writer) overlay_writer->write(frame, row, g);
    if (live && !stopped_by_user && !live->update(frame, row, g, row.frame == 0 ? 0.0 : tracker.last_ms)) {
      // q/Esc: the loop stops as on Ctrl-C and writes the frames so far.
      stopped_by_user = true;
      requestInterrupt(SIGINT);
    }
  };
  TrackSummary s;
  std::vector<TrackRow> rows;
  try {
    s = runTracking(source, tracker, init_corners, gt ? &*gt : nullptr, ropts, &rows);
  } catch (const Interrupted& e) {
    // Stopped while learning: no track and no overlay, but the summary (and
    // --json) still says what happened, as `timeout -s INT` users expect.
    std::fprintf(stderr, "invjac-track: %s before the first frame was tracked; nothing written\n", e.what());
    overlay_writer.reset();
    s.method = tracker.method();
    s.interrupted = true;
    s.has_gt = gt.has_value();
  }
  live.reset();
  if (stopped_by_user) {
    clearInterrupt();
    s.interrupted = false;
    std::fprintf(stderr, "invjac-track: stopped from the window after %d frames\n", s.frames);
  }
  if (overlay_writer) overlay_writer->finish();  // the video replaces the previous one only now
  // A pose track of a sequence folder with poses.csv: its pose error.
  std::optional<PoseTrackError> pose_error;
  if (pose_output && !rows.empty() && !folder.empty() && fs::exists(fs::path(folder) / "poses.csv"))
    pose_error = comparePoses(rows, readPosesCsv((fs::path(folder) / "poses.csv").string()));

  // With the track on the standard output, everything else goes to stderr.
  std::FILE* out = isStdoutPath(a.output) ? stderr : stdout;
  printSummary(out, s, a.output);
  if (pose_error)
    std::fprintf(out,
                 "pose error (poses.csv): translation mean %.4f m, max %.4f m; rotation mean %.3f deg, max %.3f deg; "
                 "%d frames without a pose\n",
                 pose_error->translation_mean_m, pose_error->translation_max_m, pose_error->rotation_mean_deg,
                 pose_error->rotation_max_deg, pose_error->without_pose);
  if (a.json) {
    nlohmann::json j = toJson(s);
    j["warp"] = a.warp_name;
    j["refine"] = a.refine;
    if (a.show) j["stopped_by_user"] = stopped_by_user;
    j["pose_columns"] = pose_output.has_value();
    if (pose_error) {
      j["pose_error_translation_mean_m"] = pose_error->translation_mean_m;
      j["pose_error_translation_max_m"] = pose_error->translation_max_m;
      j["pose_error_rotation_mean_deg"] = pose_error->rotation_mean_deg;
      j["pose_error_rotation_max_deg"] = pose_error->rotation_max_deg;
      j["frames_without_pose"] = pose_error->without_pose;
    }
    std::fprintf(out, "%s\n", j.dump(2).c_str());
  }
  if (s.interrupted) {
    if (s.frames > 0)
      std::fprintf(stderr, "invjac-track: interrupted after %d frames; %s holds them\n", s.frames, a.output.c_str());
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
    std::fprintf(stderr, "invjac-track: error: %s\n", e.what());
    return 1;
  }
}
