#include "invjac/servo/intensity_features.hpp"

#include <cmath>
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

std::string IntensityLayout::describe() const {
  std::ostringstream s;
  s.precision(17);
  s << "grid=" << grid << ";region=" << region_scale << ";disc=" << disc << ";blur=" << blur_sigma_px
    << ";normalize=" << normalize;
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
  // Grid in target-plane coordinates, projected through the desired pose.
  const double hw = 0.5 * target.widthMetres() * layout.region_scale;
  const double hh = 0.5 * target.heightMetres() * layout.region_scale;
  for (int i = 0; i < layout.grid; ++i) {
    for (int j = 0; j < layout.grid; ++j) {
      const double u = -1.0 + 2.0 * (j + 0.5) / layout.grid;
      const double v = -1.0 + 2.0 * (i + 0.5) / layout.grid;
      if (layout.disc && u * u + v * v > 1.0) continue;
      const Eigen::Vector3d Xc = desired_cMo * Eigen::Vector3d(u * hw, v * hh, 0.0);
      if (!(Xc.z() > 0)) throw std::invalid_argument("intensity layout: target behind the camera at the desired pose");
      const Eigen::Vector2d p = camera.project(Xc);
      if (!camera.contains(p, 1.0)) continue;
      points_.push_back(p);
      normalized_.push_back(camera.pixelToNormalized(p));
    }
  }
  if (points_.size() < 4)
    throw std::invalid_argument("intensity layout: the target is not in view at the desired pose");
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
