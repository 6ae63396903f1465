#pragma once
// cv::Mat (8-bit gray, or float gray levels) -> vpImage<unsigned char>.
#include <opencv2/core.hpp>
#include <stdexcept>
#include <visp3/core/vpImage.h>

namespace invjac {

inline void toVispImage(const cv::Mat& image, vpImage<unsigned char>& out) {
  cv::Mat gray;
  if (image.type() == CV_8UC1)
    gray = image;
  else if (image.type() == CV_32FC1)
    image.convertTo(gray, CV_8U);  // rounds and saturates
  else
    throw std::invalid_argument("toVispImage: expected an 8-bit or float gray image");
  const auto rows = static_cast<unsigned>(gray.rows), cols = static_cast<unsigned>(gray.cols);
  if (out.getHeight() != rows || out.getWidth() != cols) out.resize(rows, cols);
  for (int r = 0; r < gray.rows; ++r) {
    const unsigned char* src = gray.ptr<unsigned char>(r);
    unsigned char* dst = out[static_cast<unsigned>(r)];
    std::copy(src, src + gray.cols, dst);
  }
}

}  // namespace invjac
