#pragma once
// Synthetic tracking frames with exact ground truth: an image pasted into a
// frame through a homography (bilinear, OpenCV warpPerspective). What the
// tests and the benchmarks track.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "invjac/geometry/corners.hpp"

namespace invjac {

// Pastes `image` into `frame` through H (image pixel coordinates -> frame
// pixel coordinates, pixel centres at integers); frame pixels that H does
// not reach keep their values.
void pasteImage(const cv::Mat& image, const Eigen::Matrix3d& H, cv::Mat& frame);
// ...through the homography that takes the image's outer pixel edges (its
// rectangle from -0.5 to W - 0.5) onto `corners` (TL, TR, BR, BL).
void pasteImage(const cv::Mat& image, const Corners& corners, cv::Mat& frame);

// A width x height frame of gray 90 with the built-in texture
// (texture_size px square) pasted onto `corners`.
cv::Mat texturedFrame(const Corners& corners, int width = 640, int height = 480, int texture_size = 256);

// A 200 px square in the middle of a 640 x 480 frame.
Corners exampleQuad();

}  // namespace invjac
