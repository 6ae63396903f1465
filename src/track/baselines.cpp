#include "invjac/track/baselines.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <stdexcept>

#include "sampling.hpp"

#include "invjac/core/stopwatch.hpp"
#include "invjac/track/features.hpp"
#include "invjac/track/learning.hpp"

namespace invjac {

namespace {

// The largest rectangle of template pixels (reference coordinates) found
// by trimming, side by side, the row or column with the most pixels
// outside the frame until none is left.
cv::Rect insideRectangle(const cv::Mat& frame, const Eigen::Matrix3d& H, int width, int height) {
  std::vector<Eigen::Vector2d> centres;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) centres.emplace_back(u + 0.5, v + 0.5);
  const std::vector<char> in = insideFrame(H, centres, frame.cols, frame.rows, 0.0);
  auto outside = [&](int u, int v) { return in[static_cast<std::size_t>(v * width + u)] == 0; };
  int u0 = 0, u1 = width, v0 = 0, v1 = height;  // [u0, u1) x [v0, v1)
  while (u1 - u0 > 1 && v1 - v0 > 1) {
    int out[4] = {0, 0, 0, 0};  // left column, right column, top row, bottom row
    for (int v = v0; v < v1; ++v) {
      out[0] += outside(u0, v);
      out[1] += outside(u1 - 1, v);
    }
    for (int u = u0; u < u1; ++u) {
      out[2] += outside(u, v0);
      out[3] += outside(u, v1 - 1);
    }
    const int worst = static_cast<int>(std::max_element(out, out + 4) - out);
    if (out[worst] == 0) break;
    if (worst == 0) ++u0;
    if (worst == 1) --u1;
    if (worst == 2) ++v0;
    if (worst == 3) --v1;
  }
  return {u0, v0, u1 - u0, v1 - v0};
}

}  // namespace

Corners TemplateBaseline::corners(const Eigen::Matrix3d& H) const { return applyHomography(H, rectangleQuad(width_, height_)); }

Eigen::Matrix3d TemplateBaseline::homographyFor(const Corners& c) const {
  return homographyFromQuads(rectangleQuad(width_, height_), c);
}

void TemplateBaseline::initialize(const cv::Mat& frame, const Corners& c) {
  const Stopwatch watch;
  if (frame.empty() || frame.channels() != 1) throw std::invalid_argument(method() + ": expected a gray first frame");
  checkInitialCorners(c, frame.cols, frame.rows);
  const Eigen::Vector2i size = templateSizeFor(c, options_.max_template_side);
  width_ = size.x();
  height_ = size.y();
  H_ = homographyFor(c);
  template_ = rectifyTemplate(frame, H_, width_, height_);
  inside_ = insideRectangle(frame, H_, width_, height_);
  // The loss test's samples: those on the first frame.
  const std::vector<Eigen::Vector2d> grid = gridPoints(width_, height_, 400);
  const std::vector<char> in = insideFrame(H_, grid, frame.cols, frame.rows, 1.0);
  grid_.clear();
  for (std::size_t k = 0; k < grid.size(); ++k)
    if (in[k]) grid_.push_back(grid[k]);
  sampleWarped(frame, H_, grid_, grid_values_);
  prepare();
  init_ms_ = watch.ms();
}

TrackStep TemplateBaseline::track(const cv::Mat& frame) {
  TrackStep step;
  Eigen::Matrix3d H = H_;
  try {
    H = align(frame, H_, &step.iterations);
  } catch (const std::exception& e) {
    step.loss = LossReason::AlignmentFailed;
    step.reason = toString(step.loss) + ": " + e.what();
  }
  if (step.loss == LossReason::None) {
    TemplateMatch m;
    if (isValidQuad(corners(H), options_.loss.min_area_px)) {  // else lossTest says why, no sampling needed
      Eigen::VectorXf x;
      m.inside = sampleWarped(frame, H, grid_, x);
      m.ncc = step.correlation = robustCorrelation(x, grid_values_, &m.inliers);
    }
    step.loss = lossTest(options_.loss, corners(H), m, &step.reason);
  }
  if (step.ok()) H_ = H;
  step.corners = corners(H_);
  return step;
}

// ---- Lucas-Kanade on Ceres --------------------------------------------------

void LucasKanadeTracker::prepare() {
  // Its photometric cost reads every template pixel.
  if (inside_.area() < width_ * height_)
    throw std::invalid_argument(
        "lk-ceres: the template crosses the image border and this baseline needs all of it inside the first frame "
        "(use the hyperplane tracker or ecc)");
  PhotometricOptions o;
  o.pyramid_levels = options_.pyramid_levels;
  o.max_iterations = options_.max_iterations;
  aligner_ = std::make_unique<PhotometricAligner>(template_, o);
}

Eigen::Matrix3d LucasKanadeTracker::align(const cv::Mat& frame, const Eigen::Matrix3d& H, int* iterations) const {
  return aligner_->align(frame, H, iterations);
}

// ---- OpenCV ECC -------------------------------------------------------------

void EccTracker::prepare() {
  // ECC aligns the part of the template that was on the first frame (the
  // whole template unless it crosses the border).
  if (inside_.width < 16 || inside_.height < 16)
    throw std::invalid_argument("ecc: less than 16 x 16 template pixels lie inside the first frame");
  template_pyramid_.assign(1, template_(inside_).clone());
  for (int l = 1; l < options_.pyramid_levels; ++l) {
    if (template_pyramid_.back().cols < 16 || template_pyramid_.back().rows < 16) break;
    cv::Mat d;
    cv::pyrDown(template_pyramid_.back(), d);
    template_pyramid_.push_back(d);
  }
}

Eigen::Matrix3d EccTracker::align(const cv::Mat& frame, const Eigen::Matrix3d& H_in, int* iterations) const {
  const std::size_t L = template_pyramid_.size();
  std::vector<cv::Mat> pyr(L);
  frame.convertTo(pyr[0], CV_32F);
  for (std::size_t l = 1; l < L; ++l) cv::pyrDown(pyr[l - 1], pyr[l]);
  // ECC's warp maps template pixels (centres at integers) to image pixels;
  // template pixel (u, v) is reference point (u + 0.5, v + 0.5).
  Eigen::Matrix3d H = H_in / H_in(2, 2);
  int total = 0;
  for (std::size_t li = L; li-- > 0;) {
    const double s = std::ldexp(1.0, -static_cast<int>(li));
    Eigen::Matrix3d A;  // image pixel -> level pixel
    A << s, 0, 0.5 * s - 0.5, 0, s, 0.5 * s - 0.5, 0, 0, 1;
    Eigen::Matrix3d C;  // level template pixel -> full-resolution reference point
    C << 1 / s, 0, 0.5 / s + inside_.x, 0, 1 / s, 0.5 / s + inside_.y, 0, 0, 1;
    Eigen::Matrix3d W = A * H * C;
    W /= W(2, 2);
    cv::Mat warp(3, 3, CV_32F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) warp.at<float>(r, c) = static_cast<float>(W(r, c));
    const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options_.max_iterations, options_.epsilon);
    try {
      cv::findTransformECC(template_pyramid_[li], pyr[li], warp, cv::MOTION_HOMOGRAPHY, crit, cv::noArray(), 1);
    } catch (const cv::Exception&) {
      throw std::runtime_error("ECC did not converge");
    }
    total += options_.max_iterations;  // ECC does not report its iteration count
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) W(r, c) = static_cast<double>(warp.at<float>(r, c));
    H = A.inverse() * W * C.inverse();
    H /= H(2, 2);
    if (!H.allFinite()) throw std::runtime_error("ECC produced a non-finite warp");
  }
  if (iterations) *iterations = total;
  return H;
}

}  // namespace invjac
