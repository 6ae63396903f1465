#include "invjac/scene/view.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <utility>

#include "bilinear.hpp"

namespace invjac {

Eigen::Matrix3d homographyFromPose(const PinholeCamera& camera, const PlanarTarget& target, const Pose& cMo) {
  // A plane point (X, Y, 0) maps to X_c = [r1 r2 t] (X, Y, 1).
  Eigen::Matrix3d P;
  P.col(0) = cMo.rotation().col(0);
  P.col(1) = cMo.rotation().col(1);
  P.col(2) = cMo.translation();
  return camera.K() * P * target.textureToPlane();
}

Corners projectCorners(const PinholeCamera& camera, const PlanarTarget& target,
                                              const Pose& cMo) {
  const auto corners = target.corners();
  Corners out;
  for (std::size_t i = 0; i < 4; ++i) out[i] = camera.project(cMo * corners[i]);
  return out;
}

namespace {

using scene_detail::bilinearClamped;

// Mip-map level offset: a box-filtered level plus bilinear lookup blurs more
// than a pixel's footprint; half a level finer brings views closest to the
// area average over each pixel (what a camera integrates; measured against
// supersampled ray casting in tests/scene/test_fidelity.cpp).
const double kLodBias = -0.5;
const int kMaxAnisotropicTaps = 8;

// Everything one view needs per point, computed once per pose.
struct ViewMap {
  double g[9];  // inverse homography, image pixels -> texture pixels (row-major)
  double tex_w, tex_h;
  const std::vector<cv::Mat>* levels;
  bool antialias;
  bool continuous;
  float background;
  const cv::Mat* background_image;  // CV_32F or empty

  float backgroundAt(double x, double y) const {
    return background_image->empty() ? background : bilinearClamped(*background_image, x, y);
  }

  // Intensity of the view at image point (x, y).
  float shade(double x, double y) const {
    const double a = g[0] * x + (g[1] * y + g[2]);
    const double b = g[3] * x + (g[4] * y + g[5]);
    const double c = g[6] * x + (g[7] * y + g[8]);
    if (!(c > 0)) return backgroundAt(x, y);  // the ray misses the plane in front of the camera
    const double inv = 1.0 / c;
    const double u = a * inv, v = b * inv;
    // Texture footprint of one image pixel: the columns of d(u, v)/d(x, y).
    const double dudx = (g[0] - u * g[6]) * inv, dvdx = (g[3] - v * g[6]) * inv;
    const double dudy = (g[1] - u * g[7]) * inv, dvdy = (g[4] - v * g[7]) * inv;
    if (continuous) {
      // The pixel's share of the target, for a pixel one pixel wide: the
      // target's edges move across it continuously instead of flipping
      // whole rows of pixels from texture to background (a tilted goal's
      // horizontal edges crossing a row of pixel centres changed the view
      // by 2.7 gray levels RMS between two poses 0.1 mm apart).
      const double pu = std::sqrt(dudx * dudx + dudy * dudy), pv = std::sqrt(dvdx * dvdx + dvdy * dvdy);
      const auto cover = [](double d) { return std::clamp(0.5 + d, 0.0, 1.0); };
      const double share = cover((u + 0.5) / pu) * cover((tex_w - 0.5 - u) / pu) * cover((v + 0.5) / pv) *
                           cover((tex_h - 0.5 - v) / pv);
      if (!(share > 0)) return backgroundAt(x, y);
      const float inside = filtered(u, v, dudx, dvdx, dudy, dvdy);
      if (share >= 1) return inside;
      const float bg = backgroundAt(x, y);
      return bg + static_cast<float>(share) * (inside - bg);
    }
    if (!(u >= -0.5 && u <= tex_w - 0.5 && v >= -0.5 && v <= tex_h - 0.5)) return backgroundAt(x, y);
    return filtered(u, v, dudx, dvdx, dudy, dvdy);
  }

  // The texture at (u, v) filtered over the pixel footprint (dudx, dvdx), (dudy, dvdy).
  float filtered(double u, double v, double dudx, double dvdx, double dudy, double dvdy) const {
    const std::vector<cv::Mat>& lv = *levels;
    if (!antialias || lv.size() == 1) return bilinearClamped(lv[0], u, v);
    const double lx2 = dudx * dudx + dvdx * dvdx, ly2 = dudy * dudy + dvdy * dvdy;
    const double major2 = std::max(lx2, ly2);
    const double minor2 = std::max(std::min(lx2, ly2), 1e-300);
    const double au = lx2 >= ly2 ? dudx : dudy, av = lx2 >= ly2 ? dvdx : dvdy;
    if (!continuous) {
      if (major2 <= 1.0) return bilinearClamped(lv[0], u, v);  // magnified: no filtering needed
      // Anisotropic: up to kMaxAnisotropicTaps trilinear taps along the footprint's major
      // axis, each filtering a square of the minor axis' size.
      const int taps = std::min(kMaxAnisotropicTaps, static_cast<int>(std::ceil(std::sqrt(major2 / minor2) - 1e-9)));
      return alongMajorAxis(taps, major2, u, v, au, av);
    }
    // Continuous in the pose: the tap count follows the anisotropy r through
    // a blend of floor(r) and floor(r) + 1 taps, and magnified footprints go
    // through the same filter (its levels clamp to the texture itself).
    const double r = std::sqrt(major2 / minor2);
    if (r >= kMaxAnisotropicTaps) return alongMajorAxis(kMaxAnisotropicTaps, major2, u, v, au, av);
    const int n = std::max(1, static_cast<int>(r));
    const auto w = static_cast<float>(r - n);
    const float lo = alongMajorAxis(n, major2, u, v, au, av);
    if (w == 0.0f) return lo;
    return lo + w * (alongMajorAxis(n + 1, major2, u, v, au, av) - lo);
  }

  // `taps` trilinear taps spread along the footprint's major axis (au, av).
  float alongMajorAxis(int taps, double major2, double u, double v, double au, double av) const {
    const double tap2 = major2 / (static_cast<double>(taps) * taps);
    const double lambda = 0.5 * std::log2(tap2) + kLodBias;
    if (taps == 1) return trilinear(lambda, u, v);
    float acc = 0;
    for (int i = 0; i < taps; ++i) {
      const double s = (i + 0.5) / taps - 0.5;
      acc += trilinear(lambda, u + s * au, v + s * av);
    }
    return acc / static_cast<float>(taps);
  }

  float trilinear(double lambda, double u, double v) const {
    const std::vector<cv::Mat>& lv = *levels;
    if (lambda <= 0) return bilinearClamped(lv[0], u, v);
    lambda = std::min(lambda, static_cast<double>(lv.size() - 1));
    const int l0 = static_cast<int>(lambda);
    const auto f = static_cast<float>(lambda - l0);
    const float s0 = sampleLevel(l0, u, v);
    if (f == 0.0f) return s0;
    const float s1 = sampleLevel(l0 + 1, u, v);
    return s0 + f * (s1 - s0);
  }

  // Level l covers the same texture area with fewer texels: rescale about the edges.
  float sampleLevel(int l, double u, double v) const {
    const cv::Mat& img = (*levels)[static_cast<std::size_t>(l)];
    const double sx = img.cols / tex_w, sy = img.rows / tex_h;
    return bilinearClamped(img, (u + 0.5) * sx - 0.5, (v + 0.5) * sy - 0.5);
  }
};

ViewMap makeViewMap(const PinholeCamera& camera, const PlanarTarget& target, const Pose& cMo,
                    const std::vector<cv::Mat>& levels, const RenderOptions& options) {
  const Eigen::Matrix3d H = homographyFromPose(camera, target, cMo);
  // Keep G = H^-1 unscaled: the sign of its third row is the depth's sign.
  const Eigen::Matrix3d G = H.inverse();
  ViewMap m{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.g[3 * r + c] = G(r, c);
  m.tex_w = target.texture().cols;
  m.tex_h = target.texture().rows;
  m.levels = &levels;
  m.antialias = options.antialias;
  m.continuous = options.continuous_filter;
  m.background = options.background;
  m.background_image = &options.background_image;
  return m;
}

}  // namespace

ViewRenderer::ViewRenderer(const PinholeCamera& camera, const PlanarTarget& target, RenderOptions options)
    : camera_(camera), target_(target), options_(std::move(options)) {
  camera_.validate();
  if (!std::isfinite(options_.background))
    throw std::invalid_argument("ViewRenderer: background gray level must be finite");
  if (!options_.background_image.empty()) {
    const cv::Mat& bg = options_.background_image;
    if (bg.cols != camera_.width || bg.rows != camera_.height)
      throw std::invalid_argument("ViewRenderer: background image is " + std::to_string(bg.cols) + "x" +
                                  std::to_string(bg.rows) + ", the camera is " + std::to_string(camera_.width) +
                                  "x" + std::to_string(camera_.height));
    cv::Mat gray;
    if (bg.channels() == 3)
      cv::cvtColor(bg, gray, cv::COLOR_BGR2GRAY);
    else if (bg.channels() == 1)
      gray = bg;
    else
      throw std::invalid_argument("ViewRenderer: background image must be gray or BGR");
    if (gray.depth() != CV_8U && gray.depth() != CV_32F)
      throw std::invalid_argument("ViewRenderer: background image must be 8-bit or float");
    gray.convertTo(options_.background_image, CV_32F);
  }
  // Mip-map: each level halves the previous one (rounding up) by area averaging.
  cv::Mat level;
  target_.texture().convertTo(level, CV_32F);
  mipmap_.push_back(level);
  while (level.cols > 1 || level.rows > 1) {
    cv::Mat next;
    cv::resize(level, next, cv::Size((level.cols + 1) / 2, (level.rows + 1) / 2), 0, 0, cv::INTER_AREA);
    mipmap_.push_back(next);
    level = next;
  }
}

cv::Mat ViewRenderer::renderFloat(const Pose& cMo) const {
  const ViewMap m = makeViewMap(camera_, target_, cMo, mipmap_, options_);
  cv::Mat out(camera_.height, camera_.width, CV_32FC1);
  // Single-threaded on purpose: callers render many views in parallel.
  for (int y = 0; y < out.rows; ++y) {
    auto* row = out.ptr<float>(y);
    for (int x = 0; x < out.cols; ++x) row[x] = m.shade(x, y);
  }
  return out;
}

cv::Mat ViewRenderer::render(const Pose& cMo) const {
  cv::Mat out;
  renderFloat(cMo).convertTo(out, CV_8U);  // rounds and saturates
  return out;
}

void ViewRenderer::sample(const Pose& cMo, const std::vector<Eigen::Vector2d>& points, Eigen::VectorXf& out,
                          float outside_value) const {
  const ViewMap m = makeViewMap(camera_, target_, cMo, mipmap_, options_);
  out.resize(static_cast<Eigen::Index>(points.size()));
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector2d& p = points[k];
    out[static_cast<Eigen::Index>(k)] = camera_.contains(p) ? m.shade(p.x(), p.y()) : outside_value;
  }
}

bool sampleBilinear(const cv::Mat& image, double x, double y, float* value) {
  if (image.channels() != 1 || (image.depth() != CV_8U && image.depth() != CV_32F))
    throw std::invalid_argument("sampleBilinear: image must be CV_8UC1 or CV_32FC1");
  if (!(x >= 0 && y >= 0 && x <= image.cols - 1 && y <= image.rows - 1)) return false;  // also rejects NaN
  const int x0 = std::min(static_cast<int>(x), std::max(image.cols - 2, 0));
  const int y0 = std::min(static_cast<int>(y), std::max(image.rows - 2, 0));
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const auto fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  float p00, p01, p10, p11;
  if (image.depth() == CV_8U) {
    p00 = image.at<unsigned char>(y0, x0);
    p01 = image.at<unsigned char>(y0, x1);
    p10 = image.at<unsigned char>(y1, x0);
    p11 = image.at<unsigned char>(y1, x1);
  } else {
    p00 = image.at<float>(y0, x0);
    p01 = image.at<float>(y0, x1);
    p10 = image.at<float>(y1, x0);
    p11 = image.at<float>(y1, x1);
  }
  const float top = p00 + fx * (p01 - p00);
  const float bottom = p10 + fx * (p11 - p10);
  *value = top + fy * (bottom - top);
  return true;
}

void sampleBilinear(const cv::Mat& image, const std::vector<Eigen::Vector2d>& points, Eigen::VectorXf& out,
                    float outside_value, std::vector<bool>* inside) {
  out.resize(static_cast<Eigen::Index>(points.size()));
  if (inside) inside->assign(points.size(), false);
  for (std::size_t k = 0; k < points.size(); ++k) {
    float v = outside_value;
    const bool ok = sampleBilinear(image, points[k].x(), points[k].y(), &v);
    out[static_cast<Eigen::Index>(k)] = v;
    if (inside) (*inside)[k] = ok;
  }
}

}  // namespace invjac
