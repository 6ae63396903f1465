#pragma once
// Global re-detection of a lost target: where in the frame does the template
// appear as it was learned? The hyperplane tracker's recovery starts its
// verified cascade there (docs/tracker.md, "Coming back after a loss").
//
// Cheap first: the frame and the first frame's template (the pixels inside
// the initial quadrilateral, those outside the first frame masked out) are
// both shrunk by the whole factor that leaves the template's shorter side
// `coarse_side` px or a little less, and their
// masked NCC (cv::matchTemplate, TM_CCOEFF_NORMED) is computed at every
// position. Its best few peaks, apart by at least half the template, are the
// places worth a full cascade pass; nothing found here is accepted without
// the tracker's verification.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "invjac/track/homography.hpp"

namespace invjac {

struct RedetectOptions {
  // The template's shorter side in the coarse images (px): 16 keeps the
  // disc-sized texture of a weakly textured template and makes the NCC map
  // of a 640 x 480 frame with a 100 px template about 100 x 75 positions.
  int coarse_side = 16;
  int peaks = 4;          // places handed to the verified cascade, best first
  double min_score = 0.3;  // coarse NCC below this is not a place worth trying
  // The search window: centred on where the target was last seen, its half
  // side this many template sides on the first lost frame and growing by as
  // much with every further one, until it covers the frame; but never more
  // than max_positions coarse positions per frame (the cost of a lost frame
  // is bounded): a window so capped then visits the rest of the frame,
  // nearest first, one window per frame.
  double window_sides = 3;
  int max_positions = 12000;

  void validate() const;  // throws std::invalid_argument naming the bad field
};

class Redetector {
 public:
  // The template: `first_frame` (CV_8UC1) inside `corners`. Throws
  // std::invalid_argument for a template with no pixel inside the frame or
  // options out of range.
  Redetector(const cv::Mat& first_frame, const Corners& corners, const RedetectOptions& options = {});

  struct Place {
    Corners corners;  // the initial corners moved there
    double score = 0;  // coarse NCC
  };
  // The best places of the template on `frame` (CV_8UC1, the first frame's
  // size or any other), best first; empty when the frame is smaller than the
  // template or nothing scores min_score.
  std::vector<Place> search(const cv::Mat& frame) const;
  // The same within the search window of the `attempt`-th lost frame
  // (0: the first) around `centre` (image px, where the target was last seen).
  std::vector<Place> search(const cv::Mat& frame, const Eigen::Vector2d& centre, int attempt) const;
  // That window (image px, clipped to a frame of `size`).
  cv::Rect window(const cv::Size& size, const Eigen::Vector2d& centre, int attempt) const;

 private:
  RedetectOptions options_;
  Corners corners_;
  cv::Rect box_;         // the template's bounding box on the first frame (clipped to it)
  int factor_ = 1;       // image px per coarse px (a whole number)
  cv::Mat template_, mask_;  // coarse, CV_32F
  // The best places within `region` of the frame (image px).
  std::vector<Place> searchIn(const cv::Mat& frame, const cv::Rect& region) const;
};

}  // namespace invjac
