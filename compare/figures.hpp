#pragma once
// Figures of the comparison that io/plot.hpp does not draw: tracking overlays
// with several methods on one frame, and montages of equally sized panels.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "invjac/track/homography.hpp"

namespace invjac {

struct QuadLayer {
  std::string label;
  cv::Scalar color;  // BGR
  std::vector<Quad> quads;   // one per overlay frame
  std::vector<bool> ok;      // drawn dashed-thin when false (lost)
};

// Colour of method number i (stable across figures).
cv::Scalar methodColor(std::size_t i);

// A strip of the given gray frames (scaled to panel_width), each with every
// layer's quadrilateral, a frame label, and one legend row underneath.
cv::Mat drawOverlayStrip(const std::vector<cv::Mat>& frames, const std::vector<int>& frame_numbers,
                         const std::vector<QuadLayer>& layers, int panel_width, const std::string& title);

// Writes a PNG atomically with zlib's strongest compression (figures go into docs/).
void savePng(const std::string& path, const cv::Mat& image);

// Panels (BGR or gray) resized to panel_width x panel_height, `columns` per row,
// white padding.
cv::Mat montage(const std::vector<cv::Mat>& panels, int columns, int panel_width, int panel_height);

}  // namespace invjac
