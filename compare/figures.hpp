#pragma once
// Figures of the comparison that io/plot.hpp does not draw: tracking overlays
// (one row per method), servo image-trajectory panels and their montages.
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "invjac/geometry/corners.hpp"
#include "invjac/track/homography.hpp"

namespace invjac {

struct QuadLayer {
  std::string label;
  cv::Scalar color;  // BGR
  std::vector<Corners> quads;   // one per overlay frame
  std::vector<bool> ok;      // drawn dashed when false (lost)
};

// Tracking overlays as a grid: one row per layer (method), one column per
// frame; every panel shows that method's quadrilateral (dashed when the frame
// is reported lost) over the frame, with `reference` (ground truth, white)
// underneath when given.
cv::Mat drawOverlayGrid(const std::vector<cv::Mat>& frames, const std::vector<int>& frame_numbers,
                        const std::vector<QuadLayer>& layers, const QuadLayer* reference, int panel_width,
                        const std::string& title);

// One servo run's image trajectories for a montage: the image rectangle with
// a margin (paths that leave the image stay visible up to it), each corner's
// path, start (circle) and goal (cross), start and goal quadrilaterals.
cv::Mat drawTrajectoryPanel(const std::vector<Corners>& corners,
                            const Corners& goal, int image_width, int image_height,
                            const std::string& title, int panel_width);

// Writes a PNG atomically with zlib's strongest compression (figures go into docs/).
void savePng(const std::string& path, const cv::Mat& image);

// Equally sized panels placed at (row, column) cells; empty cells stay white.
struct Cell {
  int row, column;
  cv::Mat panel;
};
cv::Mat placeCells(const std::vector<Cell>& cells, const std::string& title);

}  // namespace invjac
