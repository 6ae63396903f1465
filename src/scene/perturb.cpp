#include "invjac/scene/perturb.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "invjac/core/angles.hpp"

namespace invjac {
namespace {

void requireFloat(const cv::Mat& image, const char* what) {
  if (image.empty() || image.type() != CV_32FC1)
    throw std::invalid_argument(std::string(what) + ": image must be a non-empty CV_32FC1");
}

// Bilinear read with edges replicated.
float readClamped(const cv::Mat& img, double x, double y) {
  x = std::clamp(x, 0.0, static_cast<double>(img.cols - 1));
  y = std::clamp(y, 0.0, static_cast<double>(img.rows - 1));
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
  const double fx = x - x0, fy = y - y0;
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y1);
  const double p00 = r0[x0], p01 = r0[x1], p10 = r1[x0], p11 = r1[x1];
  const double top = p00 + fx * (p01 - p00);
  const double bottom = p10 + fx * (p11 - p10);
  return static_cast<float>(top + fy * (bottom - top));
}

}  // namespace

void applyGainBias(cv::Mat& image, double gain, double bias) {
  requireFloat(image, "applyGainBias");
  if (!std::isfinite(gain) || !std::isfinite(bias)) throw std::invalid_argument("applyGainBias: non-finite gain or bias");
  for (int y = 0; y < image.rows; ++y) {
    auto* row = image.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x) row[x] = static_cast<float>(gain * static_cast<double>(row[x]) + bias);
  }
}

void addGaussianNoise(cv::Mat& image, double sigma, Rng& rng) {
  requireFloat(image, "addGaussianNoise");
  if (!std::isfinite(sigma) || sigma < 0)
    throw std::invalid_argument("addGaussianNoise: sigma must be a non-negative finite number");
  if (sigma == 0) return;
  for (int y = 0; y < image.rows; ++y) {
    auto* row = image.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x) row[x] = static_cast<float>(static_cast<double>(row[x]) + sigma * rng.normal());
  }
}

cv::Mat gaussianBlur(const cv::Mat& image, double sigma) {
  requireFloat(image, "gaussianBlur");
  if (!std::isfinite(sigma)) throw std::invalid_argument("gaussianBlur: sigma must be finite");
  if (sigma <= 0) return image.clone();
  const int r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> k(static_cast<std::size_t>(2 * r + 1));
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += k[static_cast<std::size_t>(i + r)] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (double& v : k) v /= sum;
  const int W = image.cols, H = image.rows;
  cv::Mat tmp(H, W, CV_32FC1), out(H, W, CV_32FC1);
  for (int y = 0; y < H; ++y) {  // horizontal pass
    const float* src = image.ptr<float>(y);
    auto* dst = tmp.ptr<float>(y);
    for (int x = 0; x < W; ++x) {
      double acc = 0;
      for (int i = -r; i <= r; ++i) acc += k[static_cast<std::size_t>(i + r)] * static_cast<double>(src[std::clamp(x + i, 0, W - 1)]);
      dst[x] = static_cast<float>(acc);
    }
  }
  for (int y = 0; y < H; ++y) {  // vertical pass
    auto* dst = out.ptr<float>(y);
    for (int x = 0; x < W; ++x) {
      double acc = 0;
      for (int i = -r; i <= r; ++i)
        acc += k[static_cast<std::size_t>(i + r)] * static_cast<double>(tmp.ptr<float>(std::clamp(y + i, 0, H - 1))[x]);
      dst[x] = static_cast<float>(acc);
    }
  }
  return out;
}

cv::Mat motionBlur(const cv::Mat& image, double length_px, double angle_rad) {
  requireFloat(image, "motionBlur");
  if (!std::isfinite(length_px) || !std::isfinite(angle_rad))
    throw std::invalid_argument("motionBlur: length and angle must be finite");
  if (length_px < 1) return image.clone();
  // Samples every half pixel along the segment: enough for a box filter.
  const int n = static_cast<int>(std::ceil(2 * length_px)) + 1;
  const double dx = std::cos(angle_rad) * length_px, dy = std::sin(angle_rad) * length_px;
  std::vector<double> ox(static_cast<std::size_t>(n)), oy(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1) - 0.5;
    ox[static_cast<std::size_t>(i)] = s * dx;
    oy[static_cast<std::size_t>(i)] = s * dy;
  }
  cv::Mat out(image.rows, image.cols, CV_32FC1);
  for (int y = 0; y < image.rows; ++y) {
    auto* dst = out.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x) {
      double acc = 0;
      for (std::size_t i = 0; i < ox.size(); ++i) acc += static_cast<double>(readClamped(image, x + ox[i], y + oy[i]));
      dst[x] = static_cast<float>(acc / n);
    }
  }
  return out;
}

void drawOccluder(cv::Mat& image, const Occluder& o) {
  requireFloat(image, "drawOccluder");
  if (!(o.half_width > 0) || !(o.half_height > 0) || !(o.stripe_period_px > 0))
    throw std::invalid_argument("drawOccluder: sizes and stripe period must be positive");
  const double c = std::cos(o.angle_rad), s = std::sin(o.angle_rad);
  const double reach = std::hypot(o.half_width, o.half_height) + 1;
  const int x0 = std::max(0, static_cast<int>(std::floor(o.cx - reach)));
  const int x1 = std::min(image.cols - 1, static_cast<int>(std::ceil(o.cx + reach)));
  const int y0 = std::max(0, static_cast<int>(std::floor(o.cy - reach)));
  const int y1 = std::min(image.rows - 1, static_cast<int>(std::ceil(o.cy + reach)));
  for (int y = y0; y <= y1; ++y) {
    auto* row = image.ptr<float>(y);
    for (int x = x0; x <= x1; ++x) {
      const double u = c * (x - o.cx) + s * (y - o.cy), v = -s * (x - o.cx) + c * (y - o.cy);
      // Coverage from the distance to the nearer edge: a one-pixel ramp.
      const double d = std::max(std::abs(u) - o.half_width, std::abs(v) - o.half_height);
      const double cover = std::clamp(0.5 - d, 0.0, 1.0);
      if (cover <= 0) continue;
      const double patch = static_cast<double>(o.gray) + static_cast<double>(o.stripe_contrast) * std::sin(2 * kPi * (u + 0.5 * v) / o.stripe_period_px);
      row[x] = static_cast<float>((1 - cover) * static_cast<double>(row[x]) + cover * patch);
    }
  }
}

}  // namespace invjac
