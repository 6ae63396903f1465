// invjac-track: track a planar template through a video, an image pattern, a
// sequence folder or a camera, with the learned hyperplane tracker or a
// baseline (docs/design.md, "Command lines").
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_checks.hpp"

#include "invjac/core/interrupt.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/geometry/camera_io.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/scene/target_io.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/model_io.hpp"
#include "invjac/track/overlay.hpp"
#include "invjac/track/run.hpp"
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

int run(int argc, char** argv) {
  CLI::App app{"Track a planar template with learned inverse Jacobians (hyperplane tracker) or a baseline."};
  std::string input, init, output, gt_path, overlay, warp_name = "homography", camera_path, target_size, model_path,
      save_model, method = "invjac", layout = "grid", ranges;
  bool refine = false, json = false, no_normalize = false, constant_velocity = false, quiet = false;
  int points = 400, samples = 0, threads = 0, max_frames = 0, iterations = 4;
  std::uint64_t seed = 1;
  double min_correlation = 0.75;
  app.add_option("--input", input, "video file, image pattern (frames/%04d.png), sequence folder or camera index")->required();
  app.add_option("--init", init, "corners of frame 0: x0,y0,x1,y1,x2,y2,x3,y3 (TL,TR,BR,BL); default: the sequence's ground truth");
  app.add_option("--output", output, "track CSV to write")->required();
  app.add_option("--gt", gt_path, "ground-truth CSV (default for a sequence folder: its groundtruth.csv)");
  app.add_option("--overlay", overlay, "overlay video (.mp4/.avi/.mkv/.mov) or directory of PNG frames");
  app.add_option("--warp", warp_name, "homography (8 corner displacements) or pose (6-DOF; needs --camera and --target-size)")
      ->check(CLI::IsMember({"homography", "pose"}));
  app.add_option("--camera", camera_path, "camera.json (pose warp; default for a sequence folder: its camera.json)");
  app.add_option("--target-size", target_size, "W_M,H_M target size in metres (pose warp; default: the sequence's target.json)");
  app.add_option("--model", model_path, "load a learned model instead of learning");
  app.add_option("--save-model", save_model, "save the learned model");
  app.add_option("--method", method, "invjac, lk-ceres or ecc")->check(CLI::IsMember({"invjac", "lk-ceres", "ecc"}));
  app.add_flag("--refine", refine, "Ceres photometric refinement after the cascade (homography)");
  app.add_option("--points", points, "sample points on the template");
  app.add_option("--layout", layout, "grid or gradient sample layout")->check(CLI::IsMember({"grid", "gradient"}));
  app.add_flag("--no-normalize", no_normalize, "use raw gray levels (no zero-mean unit-variance normalisation)");
  std::ostringstream default_ranges;
  for (double r : LearnConfig{}.ranges) default_ranges << (default_ranges.tellp() > 0 ? "," : "") << r;
  app.add_option("--ranges", ranges,
                 "cascade ranges as fractions of the template size, coarse to fine (default " + default_ranges.str() + ")");
  app.add_option("--samples", samples, "learning perturbations per level (default 3 x points)");
  app.add_option("--iterations", iterations, "predictor iterations per cascade level");
  app.add_option("--min-correlation", min_correlation, "NCC below which a frame is lost");
  app.add_flag("--constant-velocity", constant_velocity, "start each frame from a constant-velocity prediction");
  app.add_option("--seed", seed, "learning seed")->check(invjac::cli::nonNegativeInteger());
  app.add_option("--threads", threads, "learning threads (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--max-frames", max_frames, "stop after this many frames (0: all)")->check(CLI::Range(0, 1000000000));
  app.add_flag("--json", json, "print a JSON summary as the last thing on stdout");
  app.add_flag("--quiet", quiet, "no progress on stderr");
  CLI11_PARSE(app, argc, argv);
  if (quiet) Progress::setEnabled(false);
  // CLI11's range checks let NaN through.
  if (!(min_correlation >= -1 && min_correlation <= 1))
    throw std::invalid_argument("--min-correlation must be in [-1, 1]");
  // Fail before learning rather than when the track is written.
  {
    const fs::path dir = fs::path(output).parent_path();
    std::error_code ec;
    if (!dir.empty() && !fs::is_directory(dir, ec))
      throw std::invalid_argument("--output " + output + ": directory '" + dir.string() + "' does not exist");
    if (fs::is_directory(output, ec)) throw std::invalid_argument("--output " + output + " is a directory");
  }

  FrameSource source(input);
  const std::string folder = source.sequenceFolder();
  if (gt_path.empty() && !folder.empty() && fs::exists(fs::path(folder) / "groundtruth.csv"))
    gt_path = (fs::path(folder) / "groundtruth.csv").string();
  std::optional<std::vector<TrackRow>> gt;
  if (!gt_path.empty()) gt = readCornerTrack(gt_path);

  Corners init_corners;
  if (!init.empty()) {
    init_corners = parseQuad(init);
  } else if (gt && !gt->empty() && gt->front().frame == 0) {
    init_corners = gt->front().corners;
  } else {
    throw std::invalid_argument("--init is required (no sequence ground truth to take frame 0's corners from)");
  }

  LearnConfig learn;
  learn.warp = warpTypeFromString(warp_name);
  learn.layout = sampleLayoutFromString(layout);
  learn.points = points;
  learn.normalize = !no_normalize;
  if (!ranges.empty()) learn.ranges = parseNumbers(ranges, "--ranges");
  learn.samples_per_level = samples;
  learn.seed = seed;
  learn.threads = threads;
  learn.progress = !quiet;
  if (learn.warp == WarpType::Pose) {
    if (method != "invjac") throw std::invalid_argument("--warp pose is available with --method invjac only");
    if (camera_path.empty() && !folder.empty()) camera_path = (fs::path(folder) / "camera.json").string();
    if (camera_path.empty()) throw std::invalid_argument("--warp pose needs --camera camera.json");
    learn.camera = loadCameraJson(camera_path);
    if (!target_size.empty()) {
      const auto wh = parseNumbers(target_size, "--target-size");
      if (wh.size() != 2) throw std::invalid_argument("--target-size expects W_M,H_M");
      learn.target_width_m = wh[0];
      learn.target_height_m = wh[1];
    } else if (!folder.empty() && fs::exists(fs::path(folder) / "target.json")) {
      const PlanarTarget t = loadTargetJson((fs::path(folder) / "target.json").string());
      learn.target_width_m = t.widthMetres();
      learn.target_height_m = t.heightMetres();
    } else {
      throw std::invalid_argument("--warp pose needs --target-size W_M,H_M");
    }
  }
  if (method != "invjac" && (!model_path.empty() || !save_model.empty() || refine))
    throw std::invalid_argument("--model, --save-model and --refine apply to --method invjac only");

  TrackOptions topts;
  topts.refine = refine;
  topts.constant_velocity = constant_velocity;
  topts.iterations = iterations;
  topts.loss.min_correlation = min_correlation;
  std::unique_ptr<FrameTracker> tracker;
  HyperplaneTracker* hyper = nullptr;
  if (method == "invjac") {
    std::unique_ptr<HyperplaneTracker> h;
    if (!model_path.empty()) {
      TrackerModel model = loadTrackerModel(model_path);
      ExplicitLearnOptions given;
      given.points = app.count("--points") > 0;
      given.layout = app.count("--layout") > 0;
      given.normalize = app.count("--no-normalize") > 0;
      given.ranges = app.count("--ranges") > 0;
      given.samples = app.count("--samples") > 0;
      given.seed = app.count("--seed") > 0;
      const std::string mismatch = modelMismatch(model, learn, given);
      if (!mismatch.empty()) throw std::invalid_argument("--model " + model_path + ": " + mismatch);
      h = std::make_unique<HyperplaneTracker>(std::move(model), topts);
    } else {
      h = std::make_unique<HyperplaneTracker>(learn, topts);
    }
    hyper = h.get();
    tracker = std::move(h);
  } else {
    BaselineOptions b;
    b.loss.min_correlation = min_correlation;
    if (method == "ecc")
      tracker = std::make_unique<EccTracker>(b);
    else
      tracker = std::make_unique<LucasKanadeTracker>(b);
  }

  // Opened at the first tracked frame, so a run that fails at initialisation
  // (bad corners, textureless template) leaves no overlay behind.
  std::unique_ptr<OverlayWriter> overlay_writer;
  TrackRunOptions ropts;
  ropts.output = output;
  ropts.max_frames = max_frames;
  ropts.progress = !quiet;
  bool saved = false;
  ropts.on_frame = [&](const cv::Mat& frame, const TrackRow& row, const TrackRow* g) {
    if (!saved && hyper && !save_model.empty()) {  // right after learning, before any tracking
      saveTrackerModel(save_model, hyper->model());
      saved = true;
    }
    if (!overlay.empty() && !overlay_writer) overlay_writer = std::make_unique<OverlayWriter>(overlay);
    if (overlay_writer) overlay_writer->write(frame, row, g);
  };
  const TrackSummary s = runTracking(source, *tracker, init_corners, gt ? &*gt : nullptr, ropts);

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
  if (json) {
    nlohmann::json j;
    j["method"] = s.method;
    j["frames"] = s.frames;
    j["lost_frames"] = s.lost_frames;
    j["unreadable_frames"] = s.unreadable_frames;
    j["interrupted"] = s.interrupted;
    j["first_lost_frame"] = s.first_lost_frame >= 0 ? nlohmann::json(s.first_lost_frame) : nlohmann::json(nullptr);
    j["learn_ms"] = s.learn_ms;
    j["ms_per_frame_mean"] = s.ms_per_frame_mean;
    j["ms_per_frame_median"] = s.ms_per_frame_median;
    if (s.has_gt) {
      j["corner_error_mean_px"] = s.corner_error_mean_px;
      j["corner_error_median_px"] = s.corner_error_median_px;
      j["corner_error_max_px"] = s.corner_error_max_px;
      j["share_under_5px"] = s.share_under_5px;
    }
    j["warp"] = warp_name;
    j["refine"] = refine;
    std::cout << j.dump(2) << std::endl;
  }
  if (s.interrupted) {
    std::fprintf(stderr, "invjac-track: interrupted after %d frames; %s holds them\n", s.frames, output.c_str());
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
