#pragma once
// Private: the tracker's feature vector, gray levels at m template points
// seen through a homography, optionally normalised to zero mean and unit
// variance so that a gain or bias change of the lighting leaves it
// unchanged, and the correlations the loss tests compute on it. Shared by
// the learner, the cascade, the verification, the final alignment and the
// baselines; tests reach it through the source include path.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "invjac/track/features.hpp"

namespace invjac {

// The points between those of gridPoints(width, height, count): one at each
// inner corner of its cells ((nx - 1) x (ny - 1) points). Samples no
// predictor laid on a grid has seen, for verifying its result.
std::vector<Eigen::Vector2d> interleavedGridPoints(double width, double height, int count);

// Samples `image` (CV_8UC1 or CV_32FC1) at H * points (H: reference -> image)
// into `out`; returns the fraction of points that fell inside the image
// (outside points take the mean of the inside ones, so they add no contrast).
// inside: when given, receives 1 for the points inside the image, 0 otherwise.
double sampleWarped(const cv::Mat& image, const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& points,
                    Eigen::VectorXf& out, std::vector<char>* inside = nullptr);

// Zero mean, unit variance in place. A constant vector becomes all zeros and
// the function returns false.
bool normalizeFeatures(Eigen::VectorXf& x);

// Normalised cross-correlation of two vectors (1 for identical up to gain and
// bias; 0 when either is constant).
double normalizedCorrelation(const Eigen::VectorXf& a, const Eigen::VectorXf& b);

// NCC over the samples that agree: after normalising both vectors, samples
// whose difference exceeds 3 robust standard deviations (MAD) are left out
// (an occluder, a highlight). *inlier_share receives the share kept. For a
// wrong alignment the differences are large everywhere, so few are left
// out and the correlation stays low.
// *salient_agreement, when given, receives salientAgreement(a, b), from
// the same residuals.
double robustCorrelation(const Eigen::VectorXf& a, const Eigen::VectorXf& b, double* inlier_share = nullptr,
                         double* salient_agreement = nullptr);

// Of the samples where the normalised reference b lies beyond one standard
// deviation (its texture), the share whose normalised difference to a is
// within the limit robustCorrelation uses. 1 when there are fewer than 16
// samples or none is salient.
double salientAgreement(const Eigen::VectorXf& a, const Eigen::VectorXf& b);

// The template rectified to reference coordinates: a width x height CV_32F
// image, pixel (u, v) sampled from `image` at H * (u, v).
cv::Mat rectifyTemplate(const cv::Mat& image, const Eigen::Matrix3d& H, int width, int height);

// For each reference point, whether H maps it on the image at least
// `margin` px in from its border (pixel centres at integers).
std::vector<char> insideFrame(const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& points, int image_width,
                              int image_height, double margin);

}  // namespace invjac
