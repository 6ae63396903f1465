#pragma once
// Private: what the final alignment and the parts check share about a
// template and a frame seen coarse to fine: the frame's neighbourhood of the
// template halved by 2 x 2 box averages, the template's gradients per
// octave, and the points of strongest gradient on a regular grid.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace invjac {

// The frame around the template's quadrilateral (H: reference -> image,
// width x height reference px) halved by 2 x 2 box averages, once per
// halving: images[i] is halved i + 1 times, and to_octave[i] maps frame
// coordinates to its pixels (pixel centres at integers on both). None
// when the neighbourhood in the frame is too small to be 8 x 8 pixels at
// the coarsest.
struct FramePyramid {
  std::vector<cv::Mat> images;
  std::vector<Eigen::Matrix3d> to_octave;
};
FramePyramid framePyramid(const cv::Mat& frame, const Eigen::Matrix3d& H, double width, double height, int halvings);

// The rectified template (CV_32F, reference resolution) halved `halvings`
// times, with its gradients per reference px (Sobel, central differences)
// zeroed where their support reaches outside the first frame (a template
// across the frame's border is a fill value there, with a false edge along
// it). Pixel (u, v) of the octave is reference point ((u + 0.5) sx, (v + 0.5) sy).
struct TemplateOctave {
  cv::Mat gx, gy;       // d T / d r, reference px
  double sx = 1, sy = 1;  // reference px per octave pixel
  // The gradient at reference point r (bilinear).
  void gradientAt(const std::vector<Eigen::Vector2d>& points, Eigen::VectorXf& dx, Eigen::VectorXf& dy) const;
};
TemplateOctave templateOctave(const cv::Mat& rectified, int halvings, const Eigen::Matrix3d& H_template,
                              int frame_cols, int frame_rows);

// The `count` points of a grid of count x candidates over the octave with
// the strongest gradient, in reference coordinates (raster order), within
// the reference rectangle `area` (the whole template when empty).
std::vector<Eigen::Vector2d> strongestGradientPoints(const TemplateOctave& octave, int count, int candidates,
                                                     const Eigen::Vector4d& area = Eigen::Vector4d::Zero());

}  // namespace invjac
