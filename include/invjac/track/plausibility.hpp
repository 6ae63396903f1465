#pragma once
// Whether the quadrilateral a frame gives can follow from the one before by
// a motion a real target makes between two frames. A similarity (shift,
// rotation, scale) is always possible; what a frame cannot do is change
// the quadrilateral's shape much (a corner running off along a weakly
// constrained direction, a flip to another quadrilateral, a sliver) or its
// size by a large factor. The tracker rejects such estimates whatever their
// correlation with the template (docs/tracker.md, "Verification").
#include <string>

#include "invjac/track/homography.hpp"

namespace invjac {

struct QuadMotion {
  // Largest distance of a corner from the best similarity fit of the
  // previous quadrilateral onto the current one, in units of the previous
  // quadrilateral's mean side.
  double distortion = 0;
  double log_scale = 0;  // |log| of that similarity's scale
  double rotation = 0;   // |angle| of its rotation, radians
};
QuadMotion quadMotion(const Corners& previous, const Corners& current);

struct MotionBounds {
  // Per frame. Measured on the bundled datasets' ground truth and ECC's
  // track of mire-2: distortion at most 0.07 (very-fast), log scale 0.05,
  // rotation 12 degrees (very-fast).
  double max_distortion = 0.12;
  double max_log_scale = 0.25;
  double max_rotation = 0.5;  // radians (29 degrees): a flip to a quadrilateral whose corners are relabelled is not
  // After `frames` frames without a good estimate the bounds grow by these
  // per extra frame, up to the totals. The shape grows slowly: on mire-2 a
  // warp 45 px off, 0.35 of the side from the last good one 3 frames
  // before, was once accepted while the shape bound grew with the frames.
  double distortion_growth = 0.03;
  double log_scale_growth = 0.25;
  double rotation_growth = 0.5;
  double max_distortion_total = 0.3;
  double max_log_scale_total = 1.0;
  double max_rotation_total = 1.6;

  void validate() const;  // throws std::invalid_argument naming the bad field
};

// "" when the motion from `previous` (the last good estimate, `frames`
// frames ago) to `current` is plausible, otherwise what is wrong.
std::string implausibleMotion(const MotionBounds& bounds, const Corners& previous, const Corners& current, int frames = 1);

}  // namespace invjac
