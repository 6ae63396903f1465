#pragma once
// Synthetic tracking sequences: a smooth random camera trajectory (motion.hpp)
// around a planar target, rendered with optional perturbations
// (perturb.hpp), written as a sequence folder (io/sequence.hpp) with its
// ground truth and a meta.json recording how it was made and the measured
// inter-frame corner motion. Every frame depends only on the seed and its
// index, so the result does not depend on the thread count.
#include <cstdint>
#include <string>

#include "invjac/geometry/camera.hpp"
#include "invjac/scene/motion.hpp"

namespace invjac {

struct DatasetOptions {
  std::string out_dir;
  std::string texture_path;     // empty: the built-in texture
  double target_width_m = 1.0;  // height follows the texture's aspect ratio
  PinholeCamera camera{};       // 640x480, f = 500
  MotionModel motion = MotionModel::Slow;
  int frames = 120;
  std::uint64_t seed = 1;
  bool photometric = false;  // smooth gain in [0.6, 1.4] and bias in [-30, 30]
  bool blur = false;         // motion blur along the target's image motion
  bool occluder = false;     // a striped patch crossing the target
  double noise_sigma = 0;    // Gaussian noise, gray levels
  int write_frames = 0;      // > 0: write only the first write_frames frames (and
                             // CSV rows) of the full sequence, e.g. to check a
                             // committed dataset quickly; 0: all
  int threads = 0;           // 0: all hardware threads
  bool progress = true;      // progress on stderr
};

struct DatasetSummary {
  int frames = 0;
  double motion_mean_px = 0, motion_max_px = 0, motion_min_px = 0;  // measured corner motion per frame
  int frames_inside = 0;   // whole target inside the image
  int frames_outside = 0;  // whole target outside the image
  std::string meta_json;   // what was written to meta.json
};

// Throws std::invalid_argument for bad options, std::runtime_error for I/O.
DatasetSummary generateDataset(const DatasetOptions& options);

}  // namespace invjac
