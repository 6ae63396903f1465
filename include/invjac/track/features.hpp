#pragma once
// Where the tracker's feature vector is sampled: m points laid on the
// template (reference coordinates). The sampling itself is private
// (src/track/sampling.hpp).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace invjac {

enum class SampleLayout {
  Grid,      // regular grid over the template
  Gradient,  // the strongest-gradient pixels of the template, spread out
};
std::string toString(SampleLayout layout);
SampleLayout sampleLayoutFromString(const std::string& name);  // throws std::invalid_argument

// About `count` points on a regular grid with the template's aspect ratio,
// half a cell in from its border. Throws std::invalid_argument for count < 9.
std::vector<Eigen::Vector2d> gridPoints(double width, double height, int count);

// `count` points of strongest gradient magnitude of `template_image` (the
// template rectified to reference coordinates, CV_32F or CV_8U), chosen
// greedily with a minimum spacing so they do not clump on one edge.
std::vector<Eigen::Vector2d> gradientPoints(const cv::Mat& template_image, int count);

}  // namespace invjac
