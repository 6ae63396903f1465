// invjac-track: track a planar template through a video, an image pattern, a
// sequence folder or a camera, with the learned hyperplane tracker or a
// baseline (docs/design.md, "Command lines").
#include <CLI/CLI.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <utility>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_checks.hpp"

#include "invjac/core/interrupt.hpp"
#include "invjac/core/progress.hpp"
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

struct Args {
  std::string input, init, output, gt_path, overlay, warp_name = "homography", camera_path, target_size, model_path,
      save_model, method = "invjac", layout = "grid", ranges;
  bool refine = false, json = false, no_normalize = false, constant_velocity = false, quiet = false;
  int points = 400, samples = 0, threads = 0, max_frames = 0, iterations = 4;
  std::uint64_t seed = 1;
  double min_correlation = 0.75;
  ExplicitLearnOptions given;  // learning options set on the command line (checked against --model)
};

void addOptions(CLI::App& app, Args& a) {
  app.add_option("--input", a.input, "video file, image pattern (frames/%04d.png), sequence folder or camera index")
      ->required();
  app.add_option("--init", a.init,
                 "corners of frame 0: x0,y0,x1,y1,x2,y2,x3,y3 (TL,TR,BR,BL); default: the sequence's ground truth");
  app.add_option("--output", a.output, "track CSV to write")->required();
  app.add_option("--gt", a.gt_path, "ground-truth CSV (default for a sequence folder: its groundtruth.csv)");
  app.add_option("--overlay", a.overlay, "overlay video (.mp4/.avi/.mkv/.mov) or directory of PNG frames");
  app.add_option("--warp", a.warp_name,
                 "homography (8 corner displacements) or pose (6-DOF; needs --camera and --target-size)")
      ->check(CLI::IsMember({"homography", "pose"}));
  app.add_option("--camera", a.camera_path,
                 "camera.json (pose warp; default for a sequence folder: its camera.json). With a corner track, "
                 "given with or without --target-size: the track file also gets the pose per frame");
  app.add_option("--target-size", a.target_size,
                 "W_M,H_M target size in metres (pose warp; default: the sequence's target.json)");
  app.add_option("--model", a.model_path, "load a learned model instead of learning");
  app.add_option("--save-model", a.save_model, "save the learned model");
  app.add_option("--method", a.method, "invjac, lk-ceres or ecc")->check(CLI::IsMember({"invjac", "lk-ceres", "ecc"}));
  app.add_flag("--refine", a.refine, "Ceres photometric refinement after the cascade (homography)");
  app.add_option("--points", a.points, "sample points on the template");
  app.add_option("--layout", a.layout, "grid or gradient sample layout")->check(CLI::IsMember({"grid", "gradient"}));
  app.add_flag("--no-normalize", a.no_normalize, "use raw gray levels (no zero-mean unit-variance normalisation)");
  std::ostringstream default_ranges;
  for (double r : LearnConfig{}.ranges) default_ranges << (default_ranges.tellp() > 0 ? "," : "") << r;
  app.add_option("--ranges", a.ranges,
                 "cascade ranges as fractions of the template size, coarse to fine (default " + default_ranges.str() + ")");
  app.add_option("--samples", a.samples, "learning perturbations per level (default 3 x points)");
  app.add_option("--iterations", a.iterations, "predictor iterations per cascade level");
  app.add_option("--min-correlation", a.min_correlation, "NCC below which a frame is lost");
  app.add_flag("--constant-velocity", a.constant_velocity, "start each frame from a constant-velocity prediction");
  app.add_option("--seed", a.seed, "learning seed")->check(invjac::cli::nonNegativeInteger());
  app.add_option("--threads", a.threads, "learning threads (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--max-frames", a.max_frames, "stop after this many frames (0: all)")->check(CLI::Range(0, 1000000000));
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

// Fail before learning rather than when the track is written.
void checkArgs(const Args& a) {
  // CLI11's range checks let NaN through.
  if (!(a.min_correlation >= -1 && a.min_correlation <= 1))
    throw std::invalid_argument("--min-correlation must be in [-1, 1]");
  const fs::path dir = fs::path(a.output).parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::is_directory(dir, ec))
    throw std::invalid_argument("--output " + a.output + ": directory '" + dir.string() + "' does not exist");
  if (fs::is_directory(a.output, ec)) throw std::invalid_argument("--output " + a.output + " is a directory");
}

Corners initialCorners(const Args& a, const std::optional<std::vector<TrackRow>>& gt) {
  if (!a.init.empty()) return parseQuad(a.init);
  if (gt)
    if (const auto first = firstFrameCorners(*gt)) return *first;
  throw std::invalid_argument("--init is required (no sequence ground truth to take frame 0's corners from)");
}

// Camera and target size, from the options or the sequence folder; `what`
// names the feature that needs them in the error messages.
std::pair<PinholeCamera, std::array<double, 2>> poseGeometry(const Args& a, const std::string& folder,
                                                             const std::string& what) {
  const std::string camera_path = a.camera_path.empty() ? sequenceCameraPath(folder) : a.camera_path;
  if (camera_path.empty()) throw std::invalid_argument(what + " needs --camera camera.json");
  const PinholeCamera camera = loadCameraJson(camera_path);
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
void setPoseGeometry(const Args& a, const std::string& folder, LearnConfig& learn) {
  if (a.method != "invjac") throw std::invalid_argument("--warp pose is available with --method invjac only");
  const auto [camera, wh] = poseGeometry(a, folder, "--warp pose");
  learn.camera = camera;
  learn.target_width_m = wh[0];
  learn.target_height_m = wh[1];
}

// A corner track (homography warp or a baseline) writes the pose per frame
// when --camera or --target-size is given (the other may come from the
// sequence folder).
std::optional<CornerPoseEstimator> poseOutput(const Args& a, const std::string& folder) {
  if (a.warp_name == "pose" || (a.camera_path.empty() && a.target_size.empty())) return std::nullopt;
  const auto [camera, wh] = poseGeometry(a, folder, "the pose output");
  return CornerPoseEstimator(camera, wh[0], wh[1]);
}

LearnConfig learnConfig(const Args& a, const std::string& folder) {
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
  if (learn.warp == WarpType::Pose) setPoseGeometry(a, folder, learn);
  if (a.method != "invjac" && (!a.model_path.empty() || !a.save_model.empty() || a.refine))
    throw std::invalid_argument("--model, --save-model and --refine apply to --method invjac only");
  return learn;
}

// The hyperplane tracker, learned here or loaded from --model.
std::unique_ptr<HyperplaneTracker> hyperplaneTracker(const Args& a, const LearnConfig& learn) {
  TrackOptions topts;
  topts.refine = a.refine;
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

void printSummary(const TrackSummary& s, const std::string& output) {
  std::printf("method %s: %d frames, %d lost", s.method.c_str(), s.frames, s.lost_frames);
  if (s.first_lost_frame >= 0) std::printf(" (first at frame %d)", s.first_lost_frame);
  if (s.unreadable_frames > 0) std::printf(", %d unreadable", s.unreadable_frames);
  std::printf("\nlearning %.1f ms; tracking %.4f ms/frame mean, %.4f median\n", s.learn_ms, s.ms_per_frame_mean,
              s.ms_per_frame_median);
  if (s.has_gt)
    std::printf("corner error: mean %.3f px, median %.3f px, max %.3f px; %.1f %% of %d frames under 5 px\n",
                s.corner_error_mean_px, s.corner_error_median_px, s.corner_error_max_px, 100.0 * s.share_under_5px,
                s.gt_frames);
  std::printf("track written to %s\n", output.c_str());
}

int run(int argc, char** argv) {
  CLI::App app{"Track a planar template with learned inverse Jacobians (hyperplane tracker) or a baseline."};
  Args a;
  addOptions(app, a);
  CLI11_PARSE(app, argc, argv);
  a.given = givenLearnOptions(app);
  if (a.quiet) Progress::setEnabled(false);
  checkArgs(a);

  FrameSource source(a.input);
  const std::string folder = source.sequenceFolder();
  const std::string gt_path = a.gt_path.empty() ? sequenceGroundTruthPath(folder) : a.gt_path;
  std::optional<std::vector<TrackRow>> gt;
  if (!gt_path.empty()) gt = readCornerTrack(gt_path);
  const Corners init_corners = initialCorners(a, gt);
  const LearnConfig learn = learnConfig(a, folder);
  const std::optional<CornerPoseEstimator> pose_output = poseOutput(a, folder);

  std::unique_ptr<FrameTracker> tracker;
  HyperplaneTracker* hyper = nullptr;
  if (a.method == "invjac") {
    auto h = hyperplaneTracker(a, learn);
    hyper = h.get();
    tracker = std::move(h);
  } else {
    tracker = baselineTracker(a);
  }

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
    if (!a.overlay.empty() && !overlay_writer) overlay_writer = std::make_unique<OverlayWriter>(a.overlay);
    if (overlay_writer) overlay_writer->write(frame, row, g);
  };
  std::vector<TrackRow> rows;
  const TrackSummary s = runTracking(source, *tracker, init_corners, gt ? &*gt : nullptr, ropts, &rows);
  // A pose track of a sequence folder with poses.csv: its pose error.
  std::optional<PoseTrackError> pose_error;
  if (pose_output && !folder.empty() && fs::exists(fs::path(folder) / "poses.csv"))
    pose_error = comparePoses(rows, readPosesCsv((fs::path(folder) / "poses.csv").string()));

  printSummary(s, a.output);
  if (pose_error)
    std::printf("pose error (poses.csv): translation mean %.4f m, max %.4f m; rotation mean %.3f deg, max %.3f deg; "
                "%d frames without a pose\n",
                pose_error->translation_mean_m, pose_error->translation_max_m, pose_error->rotation_mean_deg,
                pose_error->rotation_max_deg, pose_error->without_pose);
  if (a.json) {
    nlohmann::json j = toJson(s);
    j["warp"] = a.warp_name;
    j["refine"] = a.refine;
    j["pose_columns"] = pose_output.has_value();
    if (pose_error) {
      j["pose_error_translation_mean_m"] = pose_error->translation_mean_m;
      j["pose_error_translation_max_m"] = pose_error->translation_max_m;
      j["pose_error_rotation_mean_deg"] = pose_error->rotation_mean_deg;
      j["pose_error_rotation_max_deg"] = pose_error->rotation_max_deg;
      j["frames_without_pose"] = pose_error->without_pose;
    }
    std::cout << j.dump(2) << std::endl;
  }
  if (s.interrupted) {
    std::fprintf(stderr, "invjac-track: interrupted after %d frames; %s holds them\n", s.frames, a.output.c_str());
    return interruptExitCode();
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  installInterruptHandler();
  try {
    return run(argc, argv);
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "invjac-track: %s before the first frame was tracked; nothing written\n", e.what());
    return interruptExitCode();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "invjac-track: error: %s\n", e.what());
    return 1;
  }
}
