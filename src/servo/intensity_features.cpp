#include "invjac/servo/intensity_features.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "invjac/scene/view.hpp"

namespace invjac {

PinholeCamera downscaledCamera(const PinholeCamera& camera, int downscale) {
  if (downscale < 1) throw std::invalid_argument("downscale must be at least 1, got " + std::to_string(downscale));
  const double s = 1.0 / downscale;
  // Pixel centres at integers: a reduced pixel covers downscale full pixels.
  return PinholeCamera(camera.fx * s, camera.fy * s, (camera.cx + 0.5) * s - 0.5, (camera.cy + 0.5) * s - 0.5,
                       camera.width / downscale, camera.height / downscale);
}

namespace {

// Radius (normalized units) of the largest disc about the principal point
// inside the image, `margin` pixels from its edges: a sample within it stays
// in the image whatever the roll.
double rollRadius(const PinholeCamera& c, double margin) {
  const double left = (c.cx + 0.5 - margin) / c.fx, right = (c.width - 0.5 - margin - c.cx) / c.fx;
  const double top = (c.cy + 0.5 - margin) / c.fy, bottom = (c.height - 0.5 - margin - c.cy) / c.fy;
  return std::max(0.0, std::min(std::min(left, right), std::min(top, bottom)));
}

// Cuts the target-plane box [u0, u1] x [v0, v1] to the bounding box of the
// image corners back-projected onto the target plane, when every corner's
// ray meets the plane in front of the camera (otherwise the image sees the
// plane up to its horizon and the box is kept).
void visibleTargetBox(const PinholeCamera& c, const Pose& cMo, double* u0, double* u1, double* v0, double* v1) {
  const Eigen::Matrix3d Rt = cMo.rotation().transpose();
  const Eigen::Vector3d o = -(Rt * cMo.translation());  // camera centre in target coordinates
  double bu0 = 1e300, bu1 = -1e300, bv0 = 1e300, bv1 = -1e300;
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(c.width - 0.5, -0.5),
                                   Eigen::Vector2d(c.width - 0.5, c.height - 0.5), Eigen::Vector2d(-0.5, c.height - 0.5)}) {
    const Eigen::Vector2d q = c.pixelToNormalized(px);
    const Eigen::Vector3d d = Rt * Eigen::Vector3d(q.x(), q.y(), 1.0);  // ray direction in target coordinates
    if (std::abs(d.z()) < 1e-12) return;
    const double s = -o.z() / d.z();
    if (!(s > 0)) return;
    const Eigen::Vector3d p = o + s * d;
    bu0 = std::min(bu0, p.x()), bu1 = std::max(bu1, p.x()), bv0 = std::min(bv0, p.y()), bv1 = std::max(bv1, p.y());
  }
  // An empty intersection (target out of view) keeps the box: the caller
  // then finds no sample in the image and says so.
  if (std::max(*u0, bu0) >= std::min(*u1, bu1) || std::max(*v0, bv0) >= std::min(*v1, bv1)) return;
  *u0 = std::max(*u0, bu0), *u1 = std::min(*u1, bu1), *v0 = std::max(*v0, bv0), *v1 = std::min(*v1, bv1);
}

}  // namespace

std::string IntensityLayout::describe() const {
  std::ostringstream s;
  s.precision(17);
  s << "grid=" << grid << ";region=" << region_scale << ";disc=" << disc << ";blur=" << blur_sigma_px
    << ";normalize=" << normalize << ";roll_disc=" << roll_disc << ";visible_grid=1";
  return s.str();
}

IntensityFeatures::IntensityFeatures(const PinholeCamera& camera, const PlanarTarget& target, const Pose& desired_cMo,
                                     const IntensityLayout& layout)
    : camera_(camera), layout_(layout) {
  if (layout.grid < 2) throw std::invalid_argument("intensity layout: grid must be at least 2, got " + std::to_string(layout.grid));
  if (!(layout.blur_sigma_px >= 0) || !std::isfinite(layout.blur_sigma_px))
    throw std::invalid_argument("intensity layout: blur sigma must be finite and non-negative");
  if (!(layout.region_scale > 0) || layout.region_scale > 1)
    throw std::invalid_argument("intensity layout: region_scale must be in (0, 1]");
  // Grid in target-plane coordinates over the visible part of the target
  // region, projected through the desired pose.
  const double hw = 0.5 * target.widthMetres() * layout.region_scale;
  const double hh = 0.5 * target.heightMetres() * layout.region_scale;
  double u0 = -hw, u1 = hw, v0 = -hh, v1 = hh;
  visibleTargetBox(camera, desired_cMo, &u0, &u1, &v0, &v1);
  covers_target_ = u0 == -hw && u1 == hw && v0 == -hh && v1 == hh;
  const double margin = 1.0;  // pixels from the image edge
  const double r_roll = rollRadius(camera, margin);
  for (int i = 0; i < layout.grid; ++i) {
    for (int j = 0; j < layout.grid; ++j) {
      const double a = (j + 0.5) / layout.grid, b = (i + 0.5) / layout.grid;
      const double x = u0 + a * (u1 - u0), y = v0 + b * (v1 - v0);
      if (layout.disc && (x * x) / (hw * hw) + (y * y) / (hh * hh) > 1.0) continue;
      const Eigen::Vector3d Xc = desired_cMo * Eigen::Vector3d(x, y, 0.0);
      if (!(Xc.z() > 0)) throw std::invalid_argument("intensity layout: target behind the camera at the desired pose");
      const Eigen::Vector2d p = camera.project(Xc);
      const Eigen::Vector2d q = camera.pixelToNormalized(p);
      if (!camera.contains(p, margin) || (layout.roll_disc && q.norm() > r_roll)) {
        covers_target_ = false;
        continue;
      }
      points_.push_back(p);
      normalized_.push_back(q);
    }
  }
  if (points_.size() < 4)
    throw std::invalid_argument("intensity layout: the target is not in view at the desired pose");
  roll_safe_ = true;
  for (const auto& q : normalized_) roll_safe_ = roll_safe_ && q.norm() <= r_roll;
}

cv::Mat IntensityFeatures::smooth(const cv::Mat& view) const {
  if (view.empty()) throw std::invalid_argument("intensity features: empty view");
  if (view.cols != camera_.width || view.rows != camera_.height)
    throw std::invalid_argument("intensity features: view is " + std::to_string(view.cols) + "x" +
                                std::to_string(view.rows) + ", expected " + std::to_string(camera_.width) + "x" +
                                std::to_string(camera_.height));
  cv::Mat f;
  if (view.type() == CV_32FC1) f = view;
  else view.convertTo(f, CV_32F);
  if (layout_.blur_sigma_px <= 0) return f;
  cv::Mat out;
  cv::GaussianBlur(f, out, cv::Size(0, 0), layout_.blur_sigma_px, layout_.blur_sigma_px, cv::BORDER_REPLICATE);
  return out;
}

double IntensityFeatures::rollMatch(const cv::Mat& smoothed, const Eigen::VectorXd& x_star, double roll,
                                    double shift_px) const {
  const double c = std::cos(roll), s = std::sin(roll);
  std::vector<Eigen::Vector2d> rotated(normalized_.size()), shifted(normalized_.size());
  for (std::size_t k = 0; k < normalized_.size(); ++k) {
    const Eigen::Vector2d& q = normalized_[k];
    rotated[k] = camera_.normalizedToPixel(Eigen::Vector2d(c * q.x() - s * q.y(), s * q.x() + c * q.y()));
  }
  double best = std::numeric_limits<double>::infinity();
  Eigen::VectorXf values;
  std::vector<bool> inside;
  // Shifts in steps of half the range: with steps of the whole range a
  // translation between two shifts (Klimt: 3.3 cm is 1.1 sigma) hid the
  // right roll (ratio 0.42 instead of 0.18 to the unrolled grid).
  const int reach = shift_px > 0 ? 2 : 0;  // without shifts, one evaluation
  for (int dy = -reach; dy <= reach; ++dy)
    for (int dx = -reach; dx <= reach; ++dx) {
      const Eigen::Vector2d d(0.5 * dx * shift_px, 0.5 * dy * shift_px);
      for (std::size_t k = 0; k < rotated.size(); ++k) shifted[k] = rotated[k] + d;
      sampleBilinear(smoothed, shifted, values, 0.0f, &inside);
      Eigen::VectorXd x = values.cast<double>();
      int n = 0;
      for (std::size_t k = 0; k < inside.size(); ++k) n += inside[k] ? 1 : 0;
      if (2 * n < static_cast<int>(inside.size())) continue;
      if (layout_.normalize) {
        double mean = 0, sq = 0;
        for (Eigen::Index k = 0; k < x.size(); ++k)
          if (inside[static_cast<std::size_t>(k)]) mean += x(k);
        mean /= n;
        for (Eigen::Index k = 0; k < x.size(); ++k)
          if (inside[static_cast<std::size_t>(k)]) sq += (x(k) - mean) * (x(k) - mean);
        x = (x.array() - mean) * (64.0 / std::max(std::sqrt(sq / n), 1e-6));
      }
      double e = 0;
      for (Eigen::Index k = 0; k < x.size(); ++k)
        if (inside[static_cast<std::size_t>(k)]) e += (x(k) - x_star(k)) * (x(k) - x_star(k));
      best = std::min(best, e / n);
    }
  return best;
}

Eigen::VectorXd IntensityFeatures::sample(const cv::Mat& smoothed, double roll) const {
  Eigen::VectorXf values;
  if (roll == 0.0) {
    sampleBilinear(smoothed, points_, values);
  } else {
    const double c = std::cos(roll), s = std::sin(roll);
    std::vector<Eigen::Vector2d> rotated(normalized_.size());
    for (std::size_t k = 0; k < normalized_.size(); ++k) {
      const Eigen::Vector2d& q = normalized_[k];
      rotated[k] = camera_.normalizedToPixel(Eigen::Vector2d(c * q.x() - s * q.y(), s * q.x() + c * q.y()));
    }
    sampleBilinear(smoothed, rotated, values);
  }
  return fromSamples(values);
}

Eigen::VectorXd IntensityFeatures::sampleTurned(const cv::Mat& smoothed, const Eigen::Matrix3d& turn,
                                                std::vector<bool>* inside) const {
  std::vector<Eigen::Vector2d> turned(normalized_.size());
  std::vector<bool> ahead(normalized_.size());
  for (std::size_t k = 0; k < normalized_.size(); ++k) {
    const Eigen::Vector3d ray = turn * Eigen::Vector3d(normalized_[k].x(), normalized_[k].y(), 1.0);
    ahead[k] = ray.z() > 1e-6;
    turned[k] = ahead[k] ? camera_.normalizedToPixel(ray.head<2>() / ray.z()) : Eigen::Vector2d(-1e9, -1e9);
  }
  Eigen::VectorXf values;
  sampleBilinear(smoothed, turned, values, 0.0f, inside);
  for (std::size_t k = 0; k < ahead.size(); ++k) (*inside)[k] = (*inside)[k] && ahead[k];
  // Normalisation (when asked for) over the samples read.
  Eigen::VectorXd x = values.cast<double>();
  if (layout_.normalize) {
    double mean = 0, sq = 0;
    int n = 0;
    for (Eigen::Index k = 0; k < x.size(); ++k)
      if ((*inside)[static_cast<std::size_t>(k)]) mean += x(k), ++n;
    mean /= std::max(n, 1);
    for (Eigen::Index k = 0; k < x.size(); ++k)
      if ((*inside)[static_cast<std::size_t>(k)]) sq += (x(k) - mean) * (x(k) - mean);
    x = (x.array() - mean) * (64.0 / std::max(std::sqrt(sq / std::max(n, 1)), 1e-6));
  }
  return x;
}

double IntensityFeatures::turnMatch(const cv::Mat& smoothed, const Eigen::VectorXd& x_star, const Eigen::Matrix3d& turn,
                                    int stride) const {
  if (layout_.normalize) {  // the mean and deviation need every sample
    std::vector<bool> inside;
    const Eigen::VectorXd x = sampleTurned(smoothed, turn, &inside);
    double e = 0;
    int n = 0;
    for (Eigen::Index k = 0; k < x.size(); ++k)
      if (inside[static_cast<std::size_t>(k)]) e += (x(k) - x_star(k)) * (x(k) - x_star(k)), ++n;
    return 2 * n < static_cast<int>(x.size()) ? std::numeric_limits<double>::infinity() : e / n;
  }
  // Called for hundreds of hypotheses an iteration: no allocation.
  double e = 0;
  int n = 0, total = 0;
  for (std::size_t k = 0; k < normalized_.size(); k += static_cast<std::size_t>(std::max(stride, 1))) {
    ++total;
    const Eigen::Vector3d ray = turn * Eigen::Vector3d(normalized_[k].x(), normalized_[k].y(), 1.0);
    if (!(ray.z() > 1e-6)) continue;
    const Eigen::Vector2d p = camera_.normalizedToPixel(ray.head<2>() / ray.z());
    float v = 0;
    if (!sampleBilinear(smoothed, p.x(), p.y(), &v)) continue;
    const double d = static_cast<double>(v) - x_star(static_cast<Eigen::Index>(k));
    e += d * d, ++n;
  }
  return 2 * n < total ? std::numeric_limits<double>::infinity() : e / n;
}

Eigen::VectorXd IntensityFeatures::fromSamples(const Eigen::VectorXf& values) const {
  Eigen::VectorXd x = values.cast<double>();
  if (layout_.normalize) {
    const double mean = x.mean();
    const double dev = std::sqrt((x.array() - mean).square().mean());
    x = (x.array() - mean) * (64.0 / std::max(dev, 1e-6));
  }
  return x;
}

}  // namespace invjac
