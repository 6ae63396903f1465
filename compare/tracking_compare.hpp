#pragma once
// Tracking side of the ViSP comparison: invjac's hyperplane tracker and
// ViSP's template trackers on the same frames from the same initial corners
// (sequence folders with ground truth, and a real sequence without), and the
// convergence-frequency experiment on one known template.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "invjac/track/homography.hpp"

namespace invjac {

struct TrackingCompareOptions {
  std::vector<std::string> datasets;   // sequence folders (datasets/NAME)
  std::string real_pattern;            // e.g. .../mire-2/image.%04d.pgm ("" : skipped)
  std::string real_name = "mire-2";
  Corners real_init{};                    // corners of the real sequence's first frame
  int max_frames = 0;                  // 0: all
  std::vector<int> overlay_frames = {0, 50, 99};  // per sequence (real: scaled to its length)
  // Convergence frequency: template = frame 0 of convergence_dataset at its ground truth.
  std::string convergence_dataset;
  std::vector<double> sigmas = {2, 5, 10, 15, 20, 25, 30, 35, 40};
  int trials = 100;
  double success_px = 1.0;
  std::uint64_t seed = 11;
  std::string out_dir;                 // tracks/, img/ and tables are written here
};

// Runs everything and returns the JSON section {"sequences": ..., "real": ..., "convergence": ...}.
nlohmann::json runTrackingComparison(const TrackingCompareOptions& options);

// Names of the compared tracking methods, invjac first.
std::vector<std::string> trackingMethodNames();

}  // namespace invjac
