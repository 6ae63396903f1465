#pragma once
// Bilinear lookup in a float image with the edge texels repeated outside it:
// the one texture read of the renderer and of the point sampler, so that
// both see the same values.
#include <algorithm>
#include <opencv2/core.hpp>

namespace invjac::scene_detail {

inline float bilinearClamped(const cv::Mat& img, double x, double y) {
  x = std::clamp(x, 0.0, static_cast<double>(img.cols - 1));
  y = std::clamp(y, 0.0, static_cast<double>(img.rows - 1));
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);  // non-negative: truncation is floor
  const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
  const auto fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y1);
  const float top = r0[x0] + fx * (r0[x1] - r0[x0]);
  const float bottom = r1[x0] + fx * (r1[x1] - r1[x0]);
  return top + fy * (bottom - top);
}

}  // namespace invjac::scene_detail
