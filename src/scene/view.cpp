#include "invjac/scene/view.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/avx2.hpp"
#include "view_map.hpp"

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

namespace scene_detail {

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
  m.level_count = static_cast<int>(levels.size());
  if (m.level_count > kMaxLevels) throw std::logic_error("ViewRenderer: too many mip-map levels");
  const auto* base = levels[0].ptr<unsigned char>();
  for (int l = 0; l < m.level_count; ++l) {
    const cv::Mat& img = levels[static_cast<std::size_t>(l)];
    m.sx[l] = img.cols / m.tex_w;
    m.sy[l] = img.rows / m.tex_h;
    m.last_x[l] = img.cols - 1;
    m.last_y[l] = img.rows - 1;
    m.last_col[l] = img.cols - 1;
    m.last_row[l] = img.rows - 1;
    m.offset[l] = img.ptr<unsigned char>() - base;
    m.step[l] = static_cast<std::int64_t>(img.step[0]);
  }
  return m;
}

}  // namespace scene_detail

namespace {

// Pixels x0 .. x0 + n - 1 of row y, four at a time where the AVX2 path takes them.
void shadeRow(const scene_detail::ViewMap& m, int y, int x0, int n, float* out) {
  int i = 0;
  if (m.continuous && m.antialias && m.level_count > 1 && useAvx2())
    for (; i + 4 <= n; i += 4)
      if (!scene_detail::shadeFourAvx2(m, x0 + i, y, out + i))
        for (int k = i; k < i + 4; ++k) out[k] = m.shade(x0 + k, y);
  for (; i < n; ++i) out[i] = m.shade(x0 + i, y);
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
  return renderFloat(cMo, cv::Rect(0, 0, camera_.width, camera_.height));
}

cv::Mat ViewRenderer::renderFloat(const Pose& cMo, const cv::Rect& region) const {
  if (region.width <= 0 || region.height <= 0 || (region & cv::Rect(0, 0, camera_.width, camera_.height)) != region)
    throw std::invalid_argument("ViewRenderer: region " + std::to_string(region.width) + "x" +
                                std::to_string(region.height) + "+" + std::to_string(region.x) + "+" +
                                std::to_string(region.y) + " is not inside the " + std::to_string(camera_.width) +
                                "x" + std::to_string(camera_.height) + " view");
  const scene_detail::ViewMap m = scene_detail::makeViewMap(camera_, target_, cMo, mipmap_, options_);
  cv::Mat out(region.height, region.width, CV_32FC1);
  // Single-threaded on purpose: callers render many views in parallel.
  for (int y = 0; y < out.rows; ++y) shadeRow(m, region.y + y, region.x, out.cols, out.ptr<float>(y));
  return out;
}

cv::Mat ViewRenderer::render(const Pose& cMo) const {
  cv::Mat out;
  renderFloat(cMo).convertTo(out, CV_8U);  // rounds and saturates
  return out;
}

void ViewRenderer::sample(const Pose& cMo, const std::vector<Eigen::Vector2d>& points, Eigen::VectorXf& out,
                          float outside_value) const {
  const scene_detail::ViewMap m = scene_detail::makeViewMap(camera_, target_, cMo, mipmap_, options_);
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
