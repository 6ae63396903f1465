#pragma once
// Figures drawn with OpenCV and written as PNG (atomically): line plots with
// axes, ticks, labels and a legend, and image-plane trajectory figures like
// the paper's figures 2-5.
#include <Eigen/Core>
#include <array>
#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace invjac {

enum class Marker { None, Circle, Square, Triangle, Diamond };

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  cv::Scalar color{0, 0, 0};  // BGR; black picks from the default palette
  Marker marker = Marker::None;  // a series of one point is drawn as a circle regardless
  // Dashed over solid in the same colour keeps coinciding curves apart.
  bool dashed = false;
  int thickness = 2;
};

// Inside: a legend box in the top right corner of the axes. Right: a column
// to the right of the axes (200 px), for legends long enough to cover data.
enum class Legend { Inside, Right };

// Axis helpers shared by every figure the project draws: a tick step of 1, 2
// or 5 times a power of ten giving about n ticks over `range`, and its label.
double niceTickStep(double range, int n);
std::string tickLabel(double v);

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  bool log_y = false;                  // log10 axis over whole decades; non-positive values are dropped
  double y_min = std::numeric_limits<double>::quiet_NaN();  // NaN: from the data
  double y_max = std::numeric_limits<double>::quiet_NaN();
  Legend legend = Legend::Inside;
  int width = 800, height = 500;
};

// Renders the plot (CV_8UC3). Throws std::invalid_argument when it has no
// finite point at all.
cv::Mat drawLinePlot(const LinePlot& plot);
void saveLinePlot(const std::string& path, const LinePlot& plot);

// The image plane (image_width x image_height) with, for each of the 4
// corners, its path, start (circle) and goal (cross); the start and goal
// quadrilaterals are outlined.
// corners are invjac::Corners (geometry/corners.hpp; io stays below geometry).
cv::Mat drawImageTrajectories(const std::vector<std::array<Eigen::Vector2d, 4>>& corners,
                              const std::array<Eigen::Vector2d, 4>& goal, int image_width, int image_height,
                              const std::string& title);
// Encodes `image` by the path's extension (PNG, or any cv::imwrite format)
// and writes it with writeTextAtomic: every write checked, fsync, rename; a
// full disk names the file and the errno text. `sync` false: no fsync (per-frame files).
void saveImage(const std::string& path, const cv::Mat& image, const std::vector<int>& params = {}, bool sync = true);

}  // namespace invjac
