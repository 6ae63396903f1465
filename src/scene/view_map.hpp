#pragma once
// Private: the renderer's per-point lookup (image point -> inverse
// homography -> filtered texture), shared by the portable path
// (ViewMap::shade, one point) and the AVX2 path (shadeFourAvx2, four
// pixels of a row), which computes the same values to the bit.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "bilinear.hpp"
#include "invjac/scene/view.hpp"

namespace invjac::scene_detail {

// Mip-map level offset: a box-filtered level plus bilinear lookup blurs more
// than a pixel's footprint; half a level finer brings views closest to the
// area average over each pixel (what a camera integrates; measured against
// supersampled ray casting in tests/scene/test_fidelity.cpp).
constexpr double kLodBias = -0.5;
constexpr int kMaxAnisotropicTaps = 8;
// More levels than a texture of int-sized sides can have.
constexpr int kMaxLevels = 40;

// Everything one view needs per point, computed once per pose.
struct ViewMap {
  double g[9];  // inverse homography, image pixels -> texture pixels (row-major)
  double tex_w, tex_h;
  const std::vector<cv::Mat>* levels;
  bool antialias;
  bool continuous;
  float background;
  const cv::Mat* background_image;  // CV_32F or empty
  // Per mip-map level: the scale from texture to level coordinates, and
  // what the AVX2 path's gathers need (bounds, row step and first texel's
  // offset in bytes from level 0's).
  int level_count;
  double sx[kMaxLevels], sy[kMaxLevels];
  double last_x[kMaxLevels], last_y[kMaxLevels];
  int last_col[kMaxLevels], last_row[kMaxLevels];
  std::int64_t offset[kMaxLevels], step[kMaxLevels];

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
    return bilinearClamped((*levels)[static_cast<std::size_t>(l)], (u + 0.5) * sx[l] - 0.5, (v + 0.5) * sy[l] - 0.5);
  }
};

ViewMap makeViewMap(const PinholeCamera& camera, const PlanarTarget& target, const Pose& cMo,
                    const std::vector<cv::Mat>& levels, const RenderOptions& options);

// Pixels (x, y) .. (x + 3, y) of the view into out with the continuous
// filter, on processors with AVX2, when all four are in front of the camera,
// those on the target take the same number of anisotropic taps, and the
// background is uniform wherever a pixel shows some; otherwise false, with
// nothing written (the caller shades them one by one).
bool shadeFourAvx2(const ViewMap& m, int x, int y, float* out);

}  // namespace invjac::scene_detail
