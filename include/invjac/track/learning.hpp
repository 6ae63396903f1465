#pragma once
// Learning a tracker model from the template itself: the first frame's
// region inside the initial corners.
//
// For every cascade level, N perturbations dtheta are drawn uniformly within
// the level's range (rejecting those that fold the template), the frame is
// sampled at perturb(reference, dtheta) and J⊕ solves J dX = dTheta with
// the generic learner (learn/learner.hpp), on all cores.
#include <opencv2/core.hpp>

#include "invjac/track/homography.hpp"
#include "invjac/track/model.hpp"

namespace invjac {

// Template size (width, height) in reference pixels for these corners: the
// mean lengths of opposite sides, scaled down to max_side when larger.
Eigen::Vector2i templateSizeFor(const Corners& corners, int max_side);

// Throws std::invalid_argument for unusable corners (degenerate, not convex,
// mostly outside `frame`) or configuration, std::runtime_error when the template
// has too little texture to learn from (constant gray level, or dX of rank
// below the number of parameters).
TrackerModel learnTrackerModel(const cv::Mat& frame, const Corners& corners, const TrackerLearnOptions& config);

// Throws std::invalid_argument saying why these corners cannot start a
// track in an image of this size (degenerate, not convex, less than half of
// the template inside it). A template may cross the border: its samples
// outside the first frame are left out.
void checkInitialCorners(const Corners& corners, int image_width, int image_height);

// The share of the template (the quadrilateral's area, sampled on a 32 x 32
// grid) that lies on the image's pixels.
double insideShare(const Corners& corners, int image_width, int image_height);

}  // namespace invjac
