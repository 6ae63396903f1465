#include "invjac/io/gray_scale.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace invjac {

cv::Mat grayChannel(const cv::Mat& frame) {
  cv::Mat g;
  if (frame.channels() == 3)
    cv::cvtColor(frame, g, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4)
    cv::cvtColor(frame, g, cv::COLOR_BGRA2GRAY);
  else if (frame.channels() == 1)
    g = frame;
  else
    throw std::invalid_argument(std::to_string(frame.channels()) + " channels (1, 3 or 4 expected)");
  return g;
}

GrayScale GrayScale::forFirstFrame(const cv::Mat& first) {
  const int d = first.depth();
  GrayScale s;
  if (d == CV_8U) return s;
  double lo = 0, hi = 255;
  if (d == CV_16U) hi = 65535;
  else if (d == CV_8S) lo = -128, hi = 127;
  else if (d == CV_16S) lo = -32768, hi = 32767;
  else {
    cv::Mat flat = first.reshape(1);
    if (d == CV_32S) flat.convertTo(flat, CV_64F);
    cv::minMaxLoc(flat, &lo, &hi);
    if (!std::isfinite(lo) || !std::isfinite(hi)) throw std::invalid_argument("the first frame holds NaN or infinite values");
    if (d != CV_32S && lo >= 0 && hi <= 1) lo = 0, hi = 1;
    if (!(hi > lo)) hi = lo + 1;  // a constant frame: anything maps it to a constant
  }
  s.scale = 255.0 / (hi - lo);
  s.offset = -lo * s.scale;
  return s;
}

cv::Mat GrayScale::apply(const cv::Mat& gray) const {
  if (gray.depth() == CV_8U) return gray;
  cv::Mat g = gray, out;
  if (g.depth() == CV_32S || g.depth() == CV_8S || g.depth() == CV_16S) g.convertTo(g, CV_64F);
  g.convertTo(out, CV_8U, scale, offset);
  return out;
}

}  // namespace invjac
