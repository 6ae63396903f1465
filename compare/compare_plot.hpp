#pragma once
// Line plots for the comparison figures. Unlike io/plot.hpp's LinePlot, the
// legend sits outside the axes (ten methods would cover the data) and every
// series has its own marker and dash style, so curves that coincide (ViSP's
// IBVS laws and invjac's give the same twists) stay distinguishable: a dashed
// ViSP curve over a solid invjac curve of the same colour.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace invjac {

enum class Marker { None, Circle, Square, Triangle, Diamond };

struct StyledSeries {
  std::string label;
  std::vector<double> x, y;
  cv::Scalar color;  // BGR
  bool dashed = false;
  Marker marker = Marker::None;
  int thickness = 2;
};

struct ComparePlot {
  std::string title, x_label, y_label;
  std::vector<StyledSeries> series;
  bool log_y = false;               // non-positive values are not drawn
  double y_min = NAN, y_max = NAN;  // NaN: from the data
  int width = 960, height = 480;    // the legend takes the right 200 px
};

// Throws std::invalid_argument when no series has a finite point.
cv::Mat drawComparePlot(const ComparePlot& plot);

// Style of a method across all figures: ViSP's laws share the colour of
// invjac's law of the same name ("visp-ibvs-mean" ~ "ibvs-mean") and are dashed.
struct MethodStyle {
  cv::Scalar color;
  bool dashed;
  Marker marker;
};
MethodStyle methodStyle(const std::string& method);

}  // namespace invjac
