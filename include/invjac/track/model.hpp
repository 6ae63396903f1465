#pragma once
// A learned hyperplane tracker model: everything needed to track a template
// again without relearning, plus the configuration it was learned for.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/track/features.hpp"
#include "invjac/track/warp.hpp"

namespace invjac {

// How a model is learned. Defaults: a 400-point grid, normalised features,
// four cascade levels from 25 % down to 3 % of the template size (the
// tracker's final alignment gives the precision), 3 m samples per level,
// solved through the Gram matrix with a small ridge.
struct TrackerLearnOptions {
  WarpType warp = WarpType::Homography;
  SampleLayout layout = SampleLayout::Grid;
  int points = 400;
  bool normalize = true;
  // Fractions of the template size, coarse to fine. The tracker's final
  // alignment takes over below 3 %; without it (TrackOptions::align off)
  // add 0.015, 0.0075 for precision.
  std::vector<double> ranges = {0.25, 0.12, 0.06, 0.03};
  int samples_per_level = 0;  // 0: 3 * points
  // Ridge relative to the mean diagonal of dX dXᵀ (keeps the Gram solve well posed).
  double relative_ridge = 1e-3;
  std::uint64_t seed = 1;
  int threads = 0;
  bool progress = false;
  // Template size in reference pixels; 0: the initial quadrilateral's mean
  // side lengths, capped at max_template_side.
  int template_width = 0, template_height = 0;
  int max_template_side = 400;
  // Pose warp only.
  PinholeCamera camera;
  double target_width_m = 0, target_height_m = 0;

  void validate() const;  // throws std::invalid_argument naming the bad field
};

struct CascadeLevel {
  double range = 0;            // fraction of the template size
  Eigen::MatrixXf J;           // J⊕: parameters x points
  // (dX dXᵀ + ridge I)⁻¹, points x points: lets the level predict from the
  // samples that are present (occluded or outside the frame ones left out,
  // learn/missing_features.hpp). Empty for a model read from a format-1
  // file, which has none.
  Eigen::MatrixXf precision;
  int rank = 0;                // numerical rank of dX
  double train_residual = 0;   // RMS |J dx - dtheta| on the learning set
};

struct TrackerModel {
  TrackerLearnOptions config;          // what it was learned with (template size filled in)
  std::vector<Eigen::Vector2d> points;  // sample points, reference coordinates
  Eigen::VectorXf reference;   // features of the template at the points (normalised if config.normalize)
  Eigen::VectorXf reference_raw;  // raw gray levels at the points
  std::vector<CascadeLevel> levels;
  Pose reference_pose;         // pose warp: the pose the template was learned at
  double learn_ms = 0;

  int parameters() const;  // the warp's dimension
  // The warp model this model was learned for.
  std::unique_ptr<WarpModel> makeWarp() const;
  // Pose warp: the state the cascade was learned around (correct() needs it).
  WarpState referenceState() const;
};

}  // namespace invjac
