// The tracking options' checks: each names the field and the rule it breaks.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "invjac/track/alignment.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/cascade_options.hpp"
#include "invjac/track/frame_tracker.hpp"
#include "invjac/track/photometric.hpp"
#include "invjac/track/plausibility.hpp"
#include "invjac/track/redetect.hpp"
#include "invjac/track/tracker.hpp"

namespace invjac {
namespace {

// NaN fails every comparison, so it is refused as out of range.
template <typename T>
void inRange(const std::string& field, T value, T lo, T hi) {
  if (value >= lo && value <= hi) return;
  std::ostringstream os;
  os << field << " must be in [" << lo << ", " << hi << "], got " << value;
  throw std::invalid_argument(os.str());
}

template <typename T>
void atLeast(const std::string& field, T value, T lo) {
  if (value >= lo && std::isfinite(static_cast<double>(value))) return;
  std::ostringstream os;
  os << field << " must be at least " << lo << ", got " << value;
  throw std::invalid_argument(os.str());
}

void positive(const std::string& field, double value) {
  if (value > 0 && std::isfinite(value)) return;
  std::ostringstream os;
  os << field << " must be positive and finite, got " << value;
  throw std::invalid_argument(os.str());
}

}  // namespace

void CascadeOptions::validate() const {
  inRange("CascadeOptions::iterations", iterations, 1, 1000);
  atLeast("CascadeOptions::min_update_px", min_update_px, 0.0);
  inRange("CascadeOptions::level_exit", level_exit, 0.0, 1.0);
}

void LossOptions::validate() const {
  inRange("LossOptions::min_correlation", min_correlation, -1.0, 1.0);
  inRange("LossOptions::min_inliers", min_inliers, 0.0, 1.0);
  inRange("LossOptions::min_inside", min_inside, 0.0, 1.0);
  atLeast("LossOptions::min_area_px", min_area_px, 0.0);
}

void AlignmentOptions::validate() const {
  atLeast("AlignmentOptions::points", points, 9);
  atLeast("AlignmentOptions::candidates", candidates, 1);
  inRange("AlignmentOptions::octaves", octaves, 1, 6);
  atLeast("AlignmentOptions::min_octave_points", min_octave_points, 9);
  atLeast("AlignmentOptions::max_iterations", max_iterations, 1);
  atLeast("AlignmentOptions::coarse_update_px", coarse_update_px, 0.0);
  atLeast("AlignmentOptions::max_halvings", max_halvings, 0);
  atLeast("AlignmentOptions::huber_iterations", huber_iterations, 0);
  positive("AlignmentOptions::huber_k", huber_k);
  positive("AlignmentOptions::tukey_c", tukey_c);
  atLeast("AlignmentOptions::min_scale", min_scale, 0.0);
  atLeast("AlignmentOptions::min_update_px", min_update_px, 0.0);
  inRange("AlignmentOptions::min_inside", min_inside, 0.0, 1.0);
}

void RedetectOptions::validate() const {
  atLeast("RedetectOptions::coarse_side", coarse_side, 4);
  atLeast("RedetectOptions::peaks", peaks, 1);
  inRange("RedetectOptions::min_score", min_score, -1.0, 1.0);
  positive("RedetectOptions::window_sides", window_sides);
  atLeast("RedetectOptions::max_positions", max_positions, 16);
}

void MotionBounds::validate() const {
  positive("MotionBounds::max_distortion", max_distortion);
  positive("MotionBounds::max_log_scale", max_log_scale);
  positive("MotionBounds::max_rotation", max_rotation);
  atLeast("MotionBounds::distortion_growth", distortion_growth, 0.0);
  atLeast("MotionBounds::log_scale_growth", log_scale_growth, 0.0);
  atLeast("MotionBounds::rotation_growth", rotation_growth, 0.0);
  atLeast("MotionBounds::max_distortion_total", max_distortion_total, max_distortion);
  atLeast("MotionBounds::max_log_scale_total", max_log_scale_total, max_log_scale);
  atLeast("MotionBounds::max_rotation_total", max_rotation_total, max_rotation);
}

void PhotometricOptions::validate() const {
  atLeast("PhotometricOptions::max_iterations", max_iterations, 1);
  atLeast("PhotometricOptions::pyramid_levels", pyramid_levels, 1);
  atLeast("PhotometricOptions::max_points", max_points, 16);
  positive("PhotometricOptions::parameter_tolerance", parameter_tolerance);
}

void BaselineOptions::validate() const {
  atLeast("BaselineOptions::pyramid_levels", pyramid_levels, 1);
  atLeast("BaselineOptions::max_iterations", max_iterations, 1);
  positive("BaselineOptions::epsilon", epsilon);
  atLeast("BaselineOptions::max_template_side", max_template_side, 8);
  loss.validate();
}

void TrackOptions::validate() const {
  atLeast("TrackOptions::recovery_passes", recovery_passes, 1);
  inRange("TrackOptions::recovery_margin", recovery_margin, 0.0, 2.0);
  inRange("TrackOptions::min_template_constraint", min_template_constraint, 0.0, 10.0);
  cascade.validate();
  inRange("TrackOptions::robust_below", robust_below, 0.0, 1.0);
  atLeast("TrackOptions::robust_drop", robust_drop, 1.0);
  inRange("TrackOptions::robust_slack", robust_slack, 0.0, 2.0);
  atLeast("TrackOptions::robust_gain", robust_gain, 0.0);
  inRange("TrackOptions::robust_refine_range", robust_refine_range, 0.0, 1.0);
  inRange("TrackOptions::astray_below", astray_below, -1.0, 1.0);
  atLeast("TrackOptions::align_tolerance", align_tolerance, 0.0);
  positive("TrackOptions::align_max_move", align_max_move);
  alignment.validate();
  inRange("TrackOptions::recovery_shifts", recovery_shifts, 0, 1000);
  redetection.validate();
  positive("TrackOptions::ambiguity_px", ambiguity_px);
  positive("TrackOptions::settle_px", settle_px);
  loss.validate();
  motion.validate();
  inRange("TrackOptions::min_salient_agreement", min_salient_agreement, 0.0, 1.0);
  atLeast("TrackOptions::correlation_drop", correlation_drop, 0.0);
  inRange("TrackOptions::correlation_slack", correlation_slack, 0.0, 2.0);
  atLeast("TrackOptions::doubt_drop", doubt_drop, 0.0);
  inRange("TrackOptions::doubt_slack", doubt_slack, 0.0, 2.0);
  inRange("TrackOptions::doubt_salient_slack", doubt_salient_slack, 0.0, 1.0);
  refinement.validate();
}

}  // namespace invjac
