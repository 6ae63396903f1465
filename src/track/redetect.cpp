#include "invjac/track/redetect.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace invjac {

Redetector::Redetector(const cv::Mat& first_frame, const Corners& corners, const RedetectOptions& options)
    : options_(options), corners_(corners) {
  if (options.coarse_side < 4 || options.peaks < 1)
    throw std::invalid_argument("redetection: coarse_side must be >= 4 and peaks >= 1");
  if (first_frame.empty() || first_frame.type() != CV_8UC1)
    throw std::invalid_argument("redetection: expected a gray first frame");
  double x0 = corners[0].x(), x1 = x0, y0 = corners[0].y(), y1 = y0;
  for (const Eigen::Vector2d& c : corners) {
    x0 = std::min(x0, c.x());
    x1 = std::max(x1, c.x());
    y0 = std::min(y0, c.y());
    y1 = std::max(y1, c.y());
  }
  const cv::Rect whole(0, 0, first_frame.cols, first_frame.rows);
  box_ = cv::Rect(cv::Point(static_cast<int>(std::floor(x0)), static_cast<int>(std::floor(y0))),
                  cv::Point(static_cast<int>(std::ceil(x1)) + 1, static_cast<int>(std::ceil(y1)) + 1)) &
         whole;
  if (box_.width < 2 || box_.height < 2) throw std::invalid_argument("redetection: the template is outside the frame");
  // The quadrilateral's pixels (those outside the frame are outside the box).
  cv::Mat mask(box_.size(), CV_8U, cv::Scalar(0));
  std::vector<cv::Point> poly;
  for (const Eigen::Vector2d& c : corners)
    poly.emplace_back(static_cast<int>(std::lround(c.x())) - box_.x, static_cast<int>(std::lround(c.y())) - box_.y);
  cv::fillConvexPoly(mask, poly, cv::Scalar(255));
  // Shrunk by a whole factor: area averaging then adds whole blocks, which
  // OpenCV does several times faster than fractional ones (a 720p frame
  // shrunk 1/17.5 took 1.3 ms, a sixth of a lost frame).
  const int shorter = std::min(box_.width, box_.height);
  factor_ = std::max(1, (shorter + options.coarse_side - 1) / options.coarse_side);
  box_.width -= box_.width % factor_;
  box_.height -= box_.height % factor_;
  const cv::Size coarse(std::max(2, box_.width / factor_), std::max(2, box_.height / factor_));
  cv::Mat t, m;
  first_frame(box_).convertTo(t, CV_32F);
  cv::resize(t, template_, coarse, 0, 0, cv::INTER_AREA);
  mask(cv::Rect(cv::Point(0, 0), box_.size())).convertTo(m, CV_32F, 1.0 / 255);
  cv::resize(m, m, coarse, 0, 0, cv::INTER_AREA);
  // A coarse pixel counts when it is mostly the template's.
  cv::threshold(m, mask_, 0.5, 1.0, cv::THRESH_BINARY);
  if (cv::countNonZero(mask_) < 4) throw std::invalid_argument("redetection: the template is too small");
}

std::vector<Redetector::Place> Redetector::search(const cv::Mat& frame) const {
  if (frame.empty() || frame.type() != CV_8UC1) throw std::invalid_argument("redetection: expected a gray frame");
  return searchIn(frame, cv::Rect(0, 0, frame.cols, frame.rows));
}

std::vector<Redetector::Place> Redetector::search(const cv::Mat& frame, const Eigen::Vector2d& centre,
                                                  int attempt) const {
  if (frame.empty() || frame.type() != CV_8UC1) throw std::invalid_argument("redetection: expected a gray frame");
  return searchIn(frame, window(frame.size(), centre, attempt));
}

cv::Rect Redetector::window(const cv::Size& size, const Eigen::Vector2d& centre, int attempt) const {
  const cv::Rect whole(0, 0, size.width, size.height);
  if (!centre.allFinite()) return whole;
  const double side = std::max(box_.width, box_.height);
  // The largest half side whose window stays within max_positions coarse
  // positions (the template's own extent added: a window holds whole
  // template positions).
  const double cap = 0.5 * (std::sqrt(static_cast<double>(options_.max_positions)) * factor_ + side);
  const int growing = std::max(0, attempt);
  double half = options_.window_sides * side * (growing + 1);
  Eigen::Vector2d c = centre;
  if (half > cap) {
    half = cap;
    // Capped: the frame in windows of that size, nearest to where the
    // target was last seen first, one per attempt from the first capped one.
    const int first_capped = static_cast<int>(std::ceil(cap / (options_.window_sides * side))) - 1;
    // Windows overlap by a template side: every position is in one.
    const double step = std::max(1.0, 2 * half - side);
    std::vector<double> xs, ys;
    for (double x = half;; x += step) {
      xs.push_back(x);
      if (x + half >= size.width) break;
    }
    for (double y = half;; y += step) {
      ys.push_back(y);
      if (y + half >= size.height) break;
    }
    std::vector<Eigen::Vector2d> centres;
    for (double y : ys)
      for (double x : xs) centres.emplace_back(x, y);
    std::stable_sort(centres.begin(), centres.end(), [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return (a - centre).squaredNorm() < (b - centre).squaredNorm();
    });
    if (!centres.empty() && attempt > first_capped)
      c = centres[static_cast<std::size_t>(attempt - first_capped - 1) % centres.size()];
  }
  const cv::Rect w(static_cast<int>(std::floor(c.x() - half)), static_cast<int>(std::floor(c.y() - half)),
                   static_cast<int>(std::ceil(2 * half)) + 1, static_cast<int>(std::ceil(2 * half)) + 1);
  return w & whole;
}

std::vector<Redetector::Place> Redetector::searchIn(const cv::Mat& frame, const cv::Rect& region) const {
  std::vector<Place> places;
  // The region at the template's coarse scale (both shrunk the same way,
  // by whole blocks).
  const cv::Size coarse(region.width / factor_, region.height / factor_);
  if (coarse.width < template_.cols || coarse.height < template_.rows) return places;
  const cv::Rect blocks(region.x, region.y, coarse.width * factor_, coarse.height * factor_);
  cv::Mat small8, small, score;
  cv::resize(frame(blocks), small8, coarse, 0, 0, cv::INTER_AREA);  // 8-bit: several times faster than in float
  small8.convertTo(small, CV_32F);
  cv::matchTemplate(small, template_, score, cv::TM_CCOEFF_NORMED, mask_);
  // Flat windows divide by zero (OpenCV then gives 0, 1 or NaN): no
  // evidence there. A window counts as flat when its gray levels spread by
  // less than 2 levels (its bounding box; the masked part is inside it).
  cv::patchNaNs(score, -1.0);
  cv::Mat mean, mean_sq;
  cv::boxFilter(small, mean, CV_32F, template_.size(), cv::Point(0, 0), true, cv::BORDER_CONSTANT);
  cv::boxFilter(small.mul(small), mean_sq, CV_32F, template_.size(), cv::Point(0, 0), true, cv::BORDER_CONSTANT);
  const cv::Rect valid(0, 0, score.cols, score.rows);
  const cv::Mat flat = (mean_sq(valid) - mean(valid).mul(mean(valid))) < 4.0f;
  score.setTo(-1.0, flat);
  cv::threshold(score, score, 1.0, 1.0, cv::THRESH_TRUNC);
  const int rx = std::max(1, template_.cols / 2), ry = std::max(1, template_.rows / 2);
  const double sx = factor_, sy = factor_;
  for (int k = 0; k < options_.peaks; ++k) {
    double best = 0;
    cv::Point at;
    cv::minMaxLoc(score, nullptr, &best, nullptr, &at);
    if (!(best >= options_.min_score)) break;
    // The template's box on the first frame starts at box_.tl(); here at
    // `at` coarse px of the region, i.e. at region.tl() + at * (region / coarse)
    // image px (pixel centres: a coarse pixel i covers image px [i s, (i + 1) s)).
    const Eigen::Vector2d shift(region.x + at.x * sx - box_.x, region.y + at.y * sy - box_.y);
    Place p;
    p.score = best;
    for (std::size_t i = 0; i < 4; ++i) p.corners[i] = corners_[i] + shift;
    places.push_back(p);
    // Peaks closer than half the template are the same place.
    const cv::Rect around(at.x - rx, at.y - ry, 2 * rx + 1, 2 * ry + 1);
    score(around & cv::Rect(0, 0, score.cols, score.rows)).setTo(-1.0);
  }
  return places;
}

}  // namespace invjac
