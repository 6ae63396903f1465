#pragma once
// Photometric and geometric perturbations of rendered views, for realism.
// All act on CV_32FC1 images (gray levels, unclamped) so they compose before
// the final rounding. Implemented in plain arithmetic (no OpenCV filters) and
// seeded through invjac::Rng, so datasets regenerate bit-identically.
#include <opencv2/core.hpp>

#include "invjac/core/random.hpp"

namespace invjac {

// I <- gain * I + bias.
void applyGainBias(cv::Mat& image, double gain, double bias);

// Adds independent N(0, sigma^2) noise to every pixel, drawn from rng in row-major order.
void addGaussianNoise(cv::Mat& image, double sigma, Rng& rng);

// Separable Gaussian blur (kernel radius ceil(3 sigma), edges replicated).
// sigma <= 0 returns a copy.
cv::Mat gaussianBlur(const cv::Mat& image, double sigma);

// Linear motion blur: the average of the image shifted along a segment of
// `length_px` pixels centred on each pixel, at angle `angle_rad` from the
// x axis (image x right, y down). length < 1 returns a copy.
cv::Mat motionBlur(const cv::Mat& image, double length_px, double angle_rad);

// An occluding patch: a rotated rectangle of uniform gray with a pattern of
// stripes (so it has texture of its own), drawn with anti-aliased edges.
struct Occluder {
  double cx = 0, cy = 0;               // centre, pixels
  double half_width = 40, half_height = 25;
  double angle_rad = 0;
  float gray = 60.0f;                  // mean level
  float stripe_contrast = 40.0f;       // amplitude of the stripes
  double stripe_period_px = 9.0;
};

void drawOccluder(cv::Mat& image, const Occluder& occluder);

}  // namespace invjac
