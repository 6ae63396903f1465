#pragma once
// Overlay output of invjac-track: each frame with the tracked quadrilateral
// (green when ok, red when lost; the top edge thicker to show orientation) and
// the ground truth in blue, written to a video (by extension: .mp4, .avi,
// .mkv, .mov) or as DIR/NNNN.png.
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "invjac/track/track_file.hpp"

namespace invjac {

class OverlayWriter {
 public:
  // Throws std::runtime_error when the directory cannot be created; the
  // video writer is opened on the first frame (its size is needed) and a
  // failure to open it throws naming the file and the codec.
  explicit OverlayWriter(const std::string& target, double fps = 30.0);
  void write(const cv::Mat& gray, const TrackRow& row, const TrackRow* gt);
  bool isVideo() const { return video_; }

  // The frame with the quadrilaterals drawn (BGR).
  static cv::Mat draw(const cv::Mat& gray, const TrackRow& row, const TrackRow* gt);

 private:
  std::string target_;
  bool video_ = false;
  double fps_;
  cv::VideoWriter writer_;
};

}  // namespace invjac
