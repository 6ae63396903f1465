#pragma once
// What a scenario may say about how the learned laws are trained (the
// scenario file's "learning" block, docs/scenario.md). Every field left
// unset takes the default derived from the scene (servo/scene_scale.hpp),
// so a scenario needs none of them.
#include <optional>
#include <vector>

namespace invjac {

// One stage of the jplus-intensity cascade (also the smoothing, grid and
// switching ranges of photometric servoing, which shares the cascade).
struct IntensityStageOptions {
  std::optional<int> samples;              // learning perturbations N
  std::optional<int> grid;                 // grid x grid samples
  std::optional<double> blur_px;           // Gaussian sigma, working-view pixels
  std::optional<double> max_rotation_deg;  // orbit rotation range
  std::optional<double> max_translation_m; // translation range
  std::optional<double> max_roll_deg;      // extra roll range
  std::optional<double> ridge;             // Tikhonov term relative to the mean squared feature difference
};

struct IntensityLearningOptions {
  std::optional<int> downscale;        // working view = scenario camera / downscale
  std::optional<int> roll_hypotheses;  // grid rotations tried by the roll search (<= 1: none)
  std::optional<int> far_refinements;  // jplus-intensity: coarse re-reads far from the goal (0: none)
  // Empty: the default cascade. Otherwise one entry per stage, coarse to
  // fine; an entry's unset fields take the default of the stage at that
  // index (the finest default stage beyond the default count).
  std::vector<IntensityStageOptions> stages;
};

struct PointsLearningOptions {
  std::optional<int> samples;
  std::optional<double> max_rotation_deg;
  std::optional<double> max_translation_m;
  std::optional<double> roll_fraction;  // share of draws also rolled over the full circle
  std::optional<double> ridge;          // absolute Tikhonov term
};

}  // namespace invjac
