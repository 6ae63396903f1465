#pragma once
// 8-bit gray frames from images of any depth, every frame of a stream scaled
// alike (FrameSource, the Python Tracker): integer frames from their type's
// full range (a 16-bit camera's 0..65535 becomes 0..255), float frames from
// [0, 1] when the first frame lies in it (the usual convention), else from
// the first frame's min..max.
#include <opencv2/core.hpp>

namespace invjac {

// One channel of `frame`: BGR and BGRA converted to gray, any depth kept.
// Throws std::invalid_argument for another channel count.
cv::Mat grayChannel(const cv::Mat& frame);

struct GrayScale {
  double scale = 1, offset = 0;  // gray8 = saturate(value * scale + offset)

  // The scale for a stream whose first frame is `first` (any channels).
  // Throws std::invalid_argument for a float frame holding NaN or infinity.
  static GrayScale forFirstFrame(const cv::Mat& first);
  // A one-channel frame as 8-bit gray (saturating what lies outside the
  // first frame's range); 8-bit frames unchanged.
  cv::Mat apply(const cv::Mat& gray) const;
};

}  // namespace invjac
