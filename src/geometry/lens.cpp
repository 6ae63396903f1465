#include "invjac/geometry/lens.hpp"

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <opencv2/imgproc.hpp>

namespace invjac {

namespace {

// OpenCV's Brown-Conrady model (with the rational and thin-prism terms) on
// normalised coordinates; missing coefficients are 0.
Eigen::Vector2d brownDistort(const std::vector<double>& k, const Eigen::Vector2d& p) {
  auto c = [&](std::size_t i) { return i < k.size() ? k[i] : 0.0; };
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1 + c(0) * r2 + c(1) * r4 + c(4) * r6) / (1 + c(5) * r2 + c(6) * r4 + c(7) * r6);
  const double p1 = c(2), p2 = c(3);
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x) + c(8) * r2 + c(9) * r4,
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y + c(10) * r2 + c(11) * r4};
}

// Newton's method from the distorted point itself; the solution must be one
// where the model does not fold (positive Jacobian determinant).
std::optional<Eigen::Vector2d> brownUndistort(const std::vector<double>& k, const Eigen::Vector2d& d) {
  Eigen::Vector2d x = d;
  const double h = 1e-7;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d r = brownDistort(k, x) - d;
    Eigen::Matrix2d J;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d e = Eigen::Vector2d::Zero();
      e[j] = h;
      J.col(j) = (brownDistort(k, x + e) - brownDistort(k, x - e)) / (2 * h);
    }
    if (!(J.determinant() > 0)) return std::nullopt;
    if (r.norm() < 1e-13) return x;
    x -= J.inverse() * r;
    if (!x.allFinite()) return std::nullopt;
  }
  if ((brownDistort(k, x) - d).norm() < 1e-9) return x;
  return std::nullopt;
}

}  // namespace

LensDistortion LensDistortion::opencv(std::vector<double> coefficients) {
  LensDistortion d;
  d.model = Model::Brown;
  d.brown = std::move(coefficients);
  d.validate();
  return d;
}

LensDistortion LensDistortion::visp(double kud_, double kdu_) {
  LensDistortion d;
  d.model = Model::Visp;
  d.kud = kud_;
  d.kdu = kdu_;
  d.validate();
  return d;
}

bool LensDistortion::isIdentity() const {
  switch (model) {
    case Model::None:
      return true;
    case Model::Brown:
      for (double c : brown)
        if (c != 0) return false;
      return true;
    case Model::Visp:
      return kud == 0 && kdu == 0;
  }
  return true;
}

void LensDistortion::validate() const {
  if (model == Model::Brown) {
    const std::size_t n = brown.size();
    if (n == 14)
      throw std::invalid_argument(
          "lens: the tilted-sensor model (14 coefficients) is not supported; 4, 5, 8 or 12 coefficients are");
    if (n != 4 && n != 5 && n != 8 && n != 12)
      throw std::invalid_argument("lens: OpenCV's model has 4, 5, 8 or 12 distortion coefficients, got " +
                                  std::to_string(n));
    for (double c : brown)
      if (!std::isfinite(c)) throw std::invalid_argument("lens: a distortion coefficient is not finite");
  } else if (model == Model::Visp) {
    if (!std::isfinite(kud) || !std::isfinite(kdu)) throw std::invalid_argument("lens: kud and kdu must be finite");
  }
}

std::string LensDistortion::describe() const {
  switch (model) {
    case Model::None:
      return "no distortion";
    case Model::Brown:
      return "OpenCV distortion (" + std::to_string(brown.size()) + " coefficients)";
    case Model::Visp:
      return "ViSP distortion (kud " + std::to_string(kud) + ", kdu " + std::to_string(kdu) + ")";
  }
  return "?";
}

void CalibratedCamera::validate() const {
  pinhole.validate();
  lens.validate();
}

Eigen::Vector2d CalibratedCamera::distort(const Eigen::Vector2d& ideal) const {
  if (!distorted()) return ideal;
  const Eigen::Vector2d xn = pinhole.pixelToNormalized(ideal);
  if (lens.model == LensDistortion::Model::Visp)
    return pinhole.normalizedToPixel(xn * (1 + lens.kud * xn.squaredNorm()));
  return pinhole.normalizedToPixel(brownDistort(lens.brown, xn));
}

std::optional<Eigen::Vector2d> CalibratedCamera::undistort(const Eigen::Vector2d& observed) const {
  if (!distorted()) return observed;
  const Eigen::Vector2d xd = pinhole.pixelToNormalized(observed);
  if (lens.model == LensDistortion::Model::Visp)
    return pinhole.normalizedToPixel(xd * (1 + lens.kdu * xd.squaredNorm()));
  const auto xn = brownUndistort(lens.brown, xd);
  if (!xn) return std::nullopt;
  return pinhole.normalizedToPixel(*xn);
}

Corners CalibratedCamera::distort(const Corners& ideal) const {
  Corners out = ideal;
  for (auto& c : out)
    if (c.allFinite()) c = distort(c);
  return out;
}

Corners CalibratedCamera::undistort(const Corners& observed) const {
  Corners out = observed;
  for (auto& c : out) {
    if (!c.allFinite()) continue;
    const auto u = undistort(c);
    c = u ? *u : Eigen::Vector2d::Constant(std::nan(""));
  }
  return out;
}

FrameUndistorter::FrameUndistorter(const CalibratedCamera& camera)
    : size_(camera.pinhole.width, camera.pinhole.height) {
  camera.validate();
  // Each ideal pixel reads the observed image where the lens put it.
  cv::Mat map(size_, CV_32FC2);
  for (int y = 0; y < size_.height; ++y) {
    auto* row = map.ptr<cv::Vec2f>(y);
    for (int x = 0; x < size_.width; ++x) {
      const Eigen::Vector2d d = camera.distort(Eigen::Vector2d(x, y));
      row[x] = cv::Vec2f(static_cast<float>(d.x()), static_cast<float>(d.y()));
    }
  }
  // Fixed-point tables: remap is several times faster with them.
  cv::convertMaps(map, cv::noArray(), map1_, map2_, CV_16SC2);
}

cv::Mat FrameUndistorter::operator()(const cv::Mat& frame) const {
  if (frame.size() != size_)
    throw std::invalid_argument("lens: the frame is " + std::to_string(frame.cols) + "x" +
                                std::to_string(frame.rows) + ", the calibrated camera " +
                                std::to_string(size_.width) + "x" + std::to_string(size_.height));
  cv::Mat out;
  cv::remap(frame, out, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

}  // namespace invjac
