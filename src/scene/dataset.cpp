#include "invjac/scene/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "invjac/core/angles.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/parallel.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/core/random.hpp"
#include "invjac/scene/sequence.hpp"
#include "invjac/scene/perturb.hpp"
#include "invjac/scene/view.hpp"

namespace invjac {
namespace {

// Sub-stream ids of the seed, one per kind of random draw.
enum Stream : std::uint64_t { kPhotometric = 1u << 20, kOccluder, kNoise = 1u << 21 };

// Smooth per-frame photometric changes: gain and bias waves, about one and a
// half cycles over the sequence, spanning the whole range.
struct Photometric {
  double gain_omega, gain_phase, bias_omega, bias_phase;
  double gain(int k) const { return 1.0 + 0.4 * std::sin(gain_omega * k + gain_phase); }
  double bias(int k) const { return 30.0 * std::sin(bias_omega * k + bias_phase); }
};

// The occluder crosses the image from left to right through the target's
// mean position, turning slowly.
struct OccluderPath {
  double y0, y1, angle0, spin;
  float gray;
  Occluder at(int k, int n, const PinholeCamera& cam) const {
    const double f = static_cast<double>(k) / std::max(1, n - 1);
    Occluder o;
    o.half_width = 0.09 * cam.width;
    o.half_height = 0.07 * cam.height;
    o.cx = -o.half_width + f * (cam.width + 2 * o.half_width);
    o.cy = y0 + f * (y1 - y0);
    o.angle_rad = angle0 + spin * f;
    o.gray = gray;
    return o;
  }
};

Eigen::Vector2d centreOf(const Corners& c) { return 0.25 * (c[0] + c[1] + c[2] + c[3]); }

void validate(const DatasetOptions& opt) {
  if (opt.out_dir.empty()) throw std::invalid_argument("generateDataset: no output folder");
  if (opt.frames < 2 || opt.frames > 100000)
    throw std::invalid_argument("generateDataset: frames must be in [2, 100000], got " + std::to_string(opt.frames));
  if (!std::isfinite(opt.noise_sigma) || opt.noise_sigma < 0 || opt.noise_sigma > 100)
    throw std::invalid_argument("generateDataset: noise sigma must be in [0, 100]");
  if (!std::isfinite(opt.target_width_m) || opt.target_width_m <= 0)
    throw std::invalid_argument("generateDataset: target width must be positive");
  if (opt.write_frames < 0 || opt.write_frames > opt.frames)
    throw std::invalid_argument("generateDataset: write_frames must be in [0, frames]");
  opt.camera.validate();
}

PlanarTarget makeTarget(const DatasetOptions& opt) {
  const cv::Mat texture = opt.texture_path.empty() ? PlanarTarget::builtin().texture()
                                                   : PlanarTarget::fromImageFile(opt.texture_path, 1, 1).texture();
  return PlanarTarget(texture, opt.target_width_m, opt.target_width_m * texture.rows / texture.cols);
}

// Everything a frame is rendered from: the poses, their corners and the
// perturbations drawn once from the seed.
struct Scene {
  std::vector<Pose> poses;
  std::vector<Corners> corners;
  Photometric photo;
  OccluderPath occ;
};

Scene makeScene(const DatasetOptions& opt, const PlanarTarget& target) {
  const int n = opt.frames;
  Scene sc;
  sc.poses = generateTrajectory(opt.camera, target, opt.motion, n, opt.seed);
  sc.corners.resize(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < sc.corners.size(); ++k) sc.corners[k] = projectCorners(opt.camera, target, sc.poses[k]);
  Rng photo_rng = Rng::stream(opt.seed, kPhotometric);
  sc.photo = {2 * kPi * photo_rng.uniform(1.2, 1.8) / n, photo_rng.uniform(0, 2 * kPi),
              2 * kPi * photo_rng.uniform(1.2, 1.8) / n, photo_rng.uniform(0, 2 * kPi)};
  double mean_y = 0;
  for (const auto& c : sc.corners) mean_y += centreOf(c).y() / n;
  Rng occ_rng = Rng::stream(opt.seed, kOccluder);
  sc.occ = {mean_y + occ_rng.uniform(-40, 40), mean_y + occ_rng.uniform(-40, 40), occ_rng.uniform(0, kPi),
            occ_rng.uniform(-1.0, 1.0), static_cast<float>(occ_rng.uniform(40, 90))};
  return sc;
}

cv::Mat renderFrame(const DatasetOptions& opt, const Scene& sc, const ViewRenderer& renderer, std::size_t i) {
  const int k = static_cast<int>(i);
  const auto& corners = sc.corners;
  cv::Mat view = renderer.renderFloat(sc.poses[i]);
  if (opt.occluder) drawOccluder(view, sc.occ.at(k, opt.frames, opt.camera));
  if (opt.blur) {
    // Exposure of 60% of the frame interval, along the centre's motion.
    const Eigen::Vector2d a = centreOf(corners[i == 0 ? 0 : i - 1]);
    const Eigen::Vector2d b = centreOf(corners[std::min<std::size_t>(i + 1, corners.size() - 1)]);
    const Eigen::Vector2d v = (b - a) / ((i == 0 || i + 1 == corners.size()) ? 1.0 : 2.0);
    const double length = std::max(2.0, 0.6 * v.norm());
    view = motionBlur(view, length, v.norm() > 0 ? std::atan2(v.y(), v.x()) : 0.0);
  }
  if (opt.photometric) applyGainBias(view, sc.photo.gain(k), sc.photo.bias(k));
  if (opt.noise_sigma > 0) {
    Rng noise = Rng::stream(opt.seed, kNoise + i);
    addGaussianNoise(view, opt.noise_sigma, noise);
  }
  cv::Mat frame;
  view.convertTo(frame, CV_8U);
  return frame;
}

// Renders frames 0..written-1 in parallel; throws Interrupted when stopped.
void renderFrames(const DatasetOptions& opt, const Scene& sc, const PlanarTarget& target,
                  const SequenceWriter& writer, int written) {
  const ViewRenderer renderer(opt.camera, target);
  Progress progress("rendering " + std::to_string(written) + " frames", static_cast<std::size_t>(written),
                    opt.progress);
  try {
    parallelFor(
        static_cast<std::size_t>(written),
        [&](std::size_t i) {
          if (interrupted()) return;  // stop within the chunk too; reported below
          writer.writeFrame(i, renderFrame(opt, sc, renderer, i));
          progress.tick();
        },
        opt.threads);
  } catch (const Interrupted&) {
    // reported below with what is left on disk
  }
  progress.finish();
  // Every frame file is complete (atomic writes) but the folder is not a
  // sequence: the ground truth and meta.json that mark it done are not written.
  if (interrupted())
    throw Interrupted("interrupted: sequence folder '" + opt.out_dir +
                      "' is incomplete (some frames, no groundtruth.csv, poses.csv or meta.json)");
}

// Corner motion between frames and the frames where the target is wholly
// inside or wholly out on the right; first_out/last_out: -1 when never out.
DatasetSummary summarize(const std::vector<Corners>& corners, const PinholeCamera& camera, int& first_out,
                         int& last_out) {
  const int n = static_cast<int>(corners.size());
  DatasetSummary sum;
  sum.frames = n;
  sum.motion_min_px = 1e300;
  for (int k = 1; k < n; ++k) {
    const double d = cornerDistance(corners[static_cast<std::size_t>(k - 1)], corners[static_cast<std::size_t>(k)]);
    sum.motion_mean_px += d / (n - 1);
    sum.motion_max_px = std::max(sum.motion_max_px, d);
    sum.motion_min_px = std::min(sum.motion_min_px, d);
  }
  first_out = -1, last_out = -1;
  for (int k = 0; k < n; ++k) {
    int inside = 0, outside_right = 0;
    for (const auto& p : corners[static_cast<std::size_t>(k)]) {
      inside += camera.contains(p);
      outside_right += p.x() > camera.width - 0.5;
    }
    if (inside == 4) ++sum.frames_inside;
    if (outside_right == 4) {
      ++sum.frames_outside;
      if (first_out < 0) first_out = k;
      last_out = k;
    }
  }
  return sum;
}

std::string metaJson(const DatasetOptions& opt, const PlanarTarget& target, const DatasetSummary& sum, int first_out,
                     int last_out) {
  nlohmann::ordered_json meta;
  meta["generator"] = "invjac-make-dataset";
  meta["seed"] = opt.seed;
  meta["motion"] = motionModelName(opt.motion);
  const MotionSpec spec = motionSpec(opt.motion);
  meta["motion_target_px_per_frame"] = {spec.min_px_per_frame, spec.max_px_per_frame};
  meta["frames"] = opt.frames;
  meta["texture"] = opt.texture_path.empty() ? "builtin" : opt.texture_path;
  meta["target_size_m"] = {target.widthMetres(), target.heightMetres()};
  meta["perturbations"] = {
      {"photometric", opt.photometric ? nlohmann::json{{"gain", {0.6, 1.4}}, {"bias", {-30, 30}}} : nlohmann::json(false)},
      {"motion_blur", opt.blur ? nlohmann::json{{"exposure", 0.6}, {"min_length_px", 2}} : nlohmann::json(false)},
      {"occluder", opt.occluder},
      {"noise_sigma", opt.noise_sigma}};
  meta["corner_motion_px"] = {{"mean", sum.motion_mean_px}, {"max", sum.motion_max_px}, {"min", sum.motion_min_px}};
  meta["frames_target_inside"] = sum.frames_inside;
  meta["frames_target_outside"] = sum.frames_outside;
  if (first_out >= 0) meta["target_outside_frames"] = {first_out, last_out};
  return meta.dump(2);
}

}  // namespace

DatasetSummary generateDataset(const DatasetOptions& opt) {
  validate(opt);
  const PlanarTarget target = makeTarget(opt);
  const Scene sc = makeScene(opt, target);
  const SequenceWriter writer(opt.out_dir, opt.camera, target);
  const int written = opt.write_frames > 0 ? opt.write_frames : opt.frames;
  writer.removeStale(static_cast<std::size_t>(written));
  renderFrames(opt, sc, target, writer, written);

  int first_out = -1, last_out = -1;
  DatasetSummary sum = summarize(sc.corners, opt.camera, first_out, last_out);
  sum.meta_json = metaJson(opt, target, sum, first_out, last_out);
  const auto end = static_cast<std::ptrdiff_t>(written);
  writer.finish(std::vector<Corners>(sc.corners.begin(), sc.corners.begin() + end),
                std::vector<Pose>(sc.poses.begin(), sc.poses.begin() + end), sum.meta_json);
  return sum;
}

}  // namespace invjac
