#include "invjac/track/synthetic_frame.hpp"

#include <map>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "invjac/scene/target.hpp"
#include "invjac/track/homography.hpp"

namespace invjac {

void pasteImage(const cv::Mat& image, const Eigen::Matrix3d& H, cv::Mat& frame) {
  cv::Mat Hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = H(r, c);
  cv::warpPerspective(image, frame, Hcv, frame.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
}

void pasteImage(const cv::Mat& image, const Corners& corners, cv::Mat& frame) {
  Corners edges = rectangleQuad(image.cols, image.rows);
  for (auto& p : edges) p -= Eigen::Vector2d(0.5, 0.5);
  pasteImage(image, homographyFromQuads(edges, corners), frame);
}

cv::Mat texturedFrame(const Corners& corners, int width, int height, int texture_size) {
  // One texture per size, made once (the tests paste thousands of frames).
  static std::mutex mutex;
  static std::map<int, cv::Mat> textures;
  cv::Mat texture;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    cv::Mat& t = textures[texture_size];
    if (t.empty()) t = builtinTexture(texture_size);
    texture = t;
  }
  cv::Mat frame(height, width, CV_8UC1, cv::Scalar(90));
  pasteImage(texture, corners, frame);
  return frame;
}

Corners exampleQuad() {
  return {Eigen::Vector2d(220, 140), Eigen::Vector2d(420, 140), Eigen::Vector2d(420, 340), Eigen::Vector2d(220, 340)};
}

}  // namespace invjac
