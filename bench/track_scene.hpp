#pragma once
// Shared by the tracker benchmarks: the built-in texture pasted into a
// 640 x 480 frame on a 200 x 200 px quadrilateral (exact ground truth).
#include <opencv2/imgproc.hpp>

#include "invjac/scene/target.hpp"
#include "invjac/track/homography.hpp"

namespace invjac::bench {

inline Corners benchQuad() {
  return {Eigen::Vector2d(220, 140), Eigen::Vector2d(420, 140), Eigen::Vector2d(420, 340), Eigen::Vector2d(220, 340)};
}

inline cv::Mat benchFrame(const Corners& corners) {
  static const cv::Mat texture = builtinTexture(256);
  Corners edges = rectangleQuad(texture.cols, texture.rows);
  for (auto& p : edges) p -= Eigen::Vector2d(0.5, 0.5);
  const Eigen::Matrix3d H = homographyFromQuads(edges, corners);
  cv::Mat Hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = H(r, c);
  cv::Mat frame(480, 640, CV_8UC1, cv::Scalar(90));
  cv::warpPerspective(texture, frame, Hcv, frame.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  return frame;
}

}  // namespace invjac::bench
