#pragma once
// The comparison figures: io/plot's line plots with the legend outside the
// axes (ten methods would cover the data) and a style per method, so that
// curves that coincide (ViSP's IBVS laws and invjac's give the same twists)
// stay distinguishable: a dashed ViSP curve over a solid invjac curve of the
// same colour.
#include <opencv2/core.hpp>
#include <string>

#include "invjac/io/plot.hpp"

namespace invjac {

// An empty 960 x 480 plot with its legend to the right of the axes.
LinePlot comparePlot(const std::string& title, const std::string& x_label, const std::string& y_label);

// Style of a method across all figures: ViSP's laws share the colour of
// invjac's law of the same name ("visp-ibvs-mean" ~ "ibvs-mean") and are dashed.
struct MethodStyle {
  cv::Scalar color;
  bool dashed;
  Marker marker;
};
MethodStyle methodStyle(const std::string& method);

// An empty series labelled and styled for `method` (without its marker
// when the series has a point per iteration).
PlotSeries methodSeries(const std::string& method, bool with_marker = true);

}  // namespace invjac
