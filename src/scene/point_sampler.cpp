#include "invjac/scene/point_sampler.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "invjac/scene/view.hpp"
#include "bilinear.hpp"

namespace invjac {
namespace {

// Scale space: level j has standard deviation kSigma0 * 2^(j/4) base texels;
// a level is decimated by 2 once its deviation reaches kDecimate of its texels
// (bilinear reads then blur it by at most 1/(6 * 2.5²) of its variance).
const double kSigma0 = 1.0;
const double kStepRatio = 1.189207115002721;  // 2^(1/4)
const double kDecimate = 2.5;
const double kPadSigmas = 4.0;
// Variance a bilinear read adds on average, in texels² of the grid read.
const double kBilinearVariance = 1.0 / 6.0;
// Variance of the renderer's pixel filter when the texture is minified
// (trilinear mip-map taps, level bias -0.5), in image pixels².
const double kPixelFilterVariance = 1.0 / 8.0;
const int kMaxTaps = 8;

using scene_detail::bilinearClamped;

// Standard normal quantiles Φ⁻¹((i + 0.5) / n), scaled to unit mean square:
// equal-weight taps at these offsets along the major axis have the variance
// asked for and a Gaussian-like profile.
struct TapTable {
  std::array<std::array<double, kMaxTaps>, kMaxTaps + 1> offset{};
  TapTable() {
    for (int n = 2; n <= kMaxTaps; ++n) {
      double ms = 0;
      for (int i = 0; i < n; ++i) {
        const double p = (i + 0.5) / n;
        double lo = -10, hi = 10;  // bisection on Φ(x) = p
        for (int it = 0; it < 100; ++it) {
          const double mid = 0.5 * (lo + hi);
          (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
        }
        offset[n][i] = 0.5 * (lo + hi);
        ms += offset[n][i] * offset[n][i];
      }
      const double k = 1.0 / std::sqrt(ms / n);
      for (int i = 0; i < n; ++i) offset[n][i] *= k;
    }
  }
};
const TapTable& taps() {
  static const TapTable t;
  return t;
}

// Copy of the level's texture area with `pad` texels on each side and at
// least (w, h) texels in all, background where the source has nothing.
cv::Mat repad(const cv::Mat& src, int src_pad, int pad, int w, int h, float background) {
  cv::Mat out(h, w, CV_32FC1, cv::Scalar(background));
  const int shift = pad - src_pad;  // out(x + shift) = src(x)
  const int x0 = std::max(0, -shift), y0 = x0;
  const int x1 = std::min(src.cols, w - shift), y1 = std::min(src.rows, h - shift);
  if (x1 > x0 && y1 > y0)
    src(cv::Rect(x0, y0, x1 - x0, y1 - y0)).copyTo(out(cv::Rect(x0 + shift, y0 + shift, x1 - x0, y1 - y0)));
  return out;
}

Eigen::Matrix3d inverseHomography(const PinholeCamera& camera, const PlanarTarget& target, const Pose& cMo) {
  // Unscaled: the sign of the third row is the depth's sign.
  return homographyFromPose(camera, target, cMo).inverse();
}

}  // namespace

SmoothedPointSampler::SmoothedPointSampler(const PinholeCamera& camera, const PlanarTarget& target, float background,
                                           double min_texture_sigma, bool model_border)
    : camera_(camera), background_(background), border_(model_border), texture_to_plane_(target.textureToPlane()) {
  camera_.validate();
  if (!std::isfinite(background)) throw std::invalid_argument("point sampler: background must be finite");
  if (!(min_texture_sigma > 0) || !std::isfinite(min_texture_sigma))
    throw std::invalid_argument("point sampler: min_texture_sigma must be positive and finite");
  // Magnified textures: upsample as the renderer magnifies (bilinear between
  // texel centres) until the smallest deviation asked for spans ~1.5 texels.
  while (upsample_ < 8 && min_texture_sigma * upsample_ < 1.5) upsample_ *= 2;
  cv::Mat base;
  target.texture().convertTo(base, CV_32F);
  if (upsample_ > 1)
    cv::resize(base, base, cv::Size(base.cols * upsample_, base.rows * upsample_), 0, 0, cv::INTER_LINEAR);
  base_w_ = base.cols, base_h_ = base.rows;
  raw_.image = base;
  raw_.variance = kBilinearVariance;

  // Level 0 from the raw texture, then each level from the previous one.
  int ext_w = base.cols, ext_h = base.rows;  // texture area in the current level's texels
  Level prev;
  prev.image = base;
  double sigma = kSigma0;
  const double max_sigma = 2.0 * std::max(base_w_, base_h_);
  for (int j = 0; sigma <= max_sigma; ++j, sigma *= kStepRatio) {
    Level l;
    l.step = prev.step;
    double variance = prev.variance;
    cv::Mat from = prev.image;
    int from_pad = prev.pad;
    if (j > 0 && sigma >= kDecimate * prev.step) {
      // Halve by exact 2x2 averages; the source, re-padded, must hold twice the new area.
      l.step = 2 * prev.step;
      l.pad = static_cast<int>(std::ceil(kPadSigmas * sigma / l.step)) + 2;
      const int new_w = (ext_w + 1) / 2, new_h = (ext_h + 1) / 2;
      const cv::Mat wide =
          repad(from, from_pad, 2 * l.pad, 2 * (2 * l.pad + new_w), 2 * (2 * l.pad + new_h), background_);
      cv::resize(wide, from, cv::Size(wide.cols / 2, wide.rows / 2), 0, 0, cv::INTER_AREA);
      from_pad = l.pad;
      ext_w = new_w, ext_h = new_h;
      variance += 0.25 * prev.step * prev.step;  // two samples prev.step apart, averaged
    } else {
      l.pad = static_cast<int>(std::ceil(kPadSigmas * sigma / l.step)) + 2;
    }
    cv::Mat canvas = repad(from, from_pad, l.pad, 2 * l.pad + ext_w, 2 * l.pad + ext_h, background_);
    if (sigma * sigma > variance + 1e-12) {
      const double inc = std::sqrt(sigma * sigma - variance) / l.step;  // in this level's texels
      cv::GaussianBlur(canvas, canvas, cv::Size(0, 0), inc, inc, cv::BORDER_REPLICATE);
      variance = sigma * sigma;
    }
    l.image = canvas;
    l.variance = variance;
    levels_.push_back(l);
    prev = l;
    prev.variance = variance;
  }
  // What a read of each level really blurs by: its own blur plus the bilinear read.
  for (Level& l : levels_) l.variance += kBilinearVariance * l.step * l.step;
}

float SmoothedPointSampler::readLevel(const Level& level, double u, double v) const {
  const double s = level.step;
  return bilinearClamped(level.image, (u + 0.5) / s - 0.5 + level.pad, (v + 0.5) / s - 0.5 + level.pad);
}

float SmoothedPointSampler::isotropic(double u, double v, double variance) const {
  if (variance <= raw_.variance || levels_.empty()) {
    // The renderer's own lookup: background beyond the texture's outer edges.
    if (!(u >= -0.5 && u <= base_w_ - 0.5 && v >= -0.5 && v <= base_h_ - 0.5)) return background_;
    return bilinearClamped(raw_.image, u, v);
  }
  // Level j has deviation ~ 2^(j/4): start from the guess and walk.
  const int last = static_cast<int>(levels_.size()) - 1;
  int j = std::clamp(static_cast<int>(2.0 * std::log2(std::max(variance, 1e-12) / (kSigma0 * kSigma0))), 0, last);
  while (j > 0 && levels_[static_cast<std::size_t>(j)].variance > variance) --j;
  while (j < last && levels_[static_cast<std::size_t>(j + 1)].variance <= variance) ++j;
  const Level& lo = levels_[static_cast<std::size_t>(j)];
  if (lo.variance > variance) {
    // Between the raw texture and level 0: mix the two by variance.
    const double w = (variance - raw_.variance) / (lo.variance - raw_.variance);
    const double a = isotropic(u, v, raw_.variance);
    return static_cast<float>((1 - w) * a + w * double(readLevel(lo, u, v)));
  }
  if (j == last) return readLevel(lo, u, v);
  const Level& hi = levels_[static_cast<std::size_t>(j + 1)];
  const double w = (variance - lo.variance) / (hi.variance - lo.variance);
  return static_cast<float>((1 - w) * double(readLevel(lo, u, v)) + w * double(readLevel(hi, u, v)));
}

double SmoothedPointSampler::textureSigma(const PinholeCamera& camera, const PlanarTarget& target, const Pose& cMo,
                                          const Eigen::Vector2d& p, double sigma_px) {
  const Eigen::Matrix3d G = inverseHomography(camera, target, cMo);
  const Eigen::Vector3d h = G * Eigen::Vector3d(p.x(), p.y(), 1.0);
  if (!(h.z() > 0)) return 0.0;
  const double u = h.x() / h.z(), v = h.y() / h.z();
  Eigen::Matrix2d A;
  A << (G(0, 0) - u * G(2, 0)) / h.z(), (G(0, 1) - u * G(2, 1)) / h.z(),  //
      (G(1, 0) - v * G(2, 0)) / h.z(), (G(1, 1) - v * G(2, 1)) / h.z();
  const Eigen::Matrix2d S = sigma_px * sigma_px * A * A.transpose();
  const double m = 0.5 * (S(0, 0) + S(1, 1)), d = std::sqrt(0.25 * (S(0, 0) - S(1, 1)) * (S(0, 0) - S(1, 1)) + S(0, 1) * S(0, 1));
  return std::sqrt(std::max(0.0, m - d));
}

namespace {

// One Gaussian of the image-space kernel along an axis: weight, mean, variance.
struct AxisTerm {
  double weight, mean, variance;
};

double normalPdf(double z) { return 0.3989422804014327 * std::exp(-0.5 * z * z); }
double normalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// Mass, mean and variance (in deviations) of the standard normal on [lo, hi].
AxisTerm normalPiece(double lo, double hi) {
  const double plo = std::isinf(lo) ? 0.0 : normalPdf(lo), phi = std::isinf(hi) ? 0.0 : normalPdf(hi);
  const double zlo = std::isinf(lo) ? 0.0 : lo * plo, zhi = std::isinf(hi) ? 0.0 : hi * phi;
  const double m = normalCdf(hi) - normalCdf(lo);
  const double mean = (plo - phi) / m;
  return {m, mean, std::max(0.0, 1.0 + (zlo - zhi) / m - mean * mean)};
}

// The 1-D kernel that GaussianBlur with BORDER_REPLICATE applies at x in a
// row of n pixels: the Gaussian N(x, s2) over the whole (unbounded) view,
// minus its mass beyond each edge (pixel centres < 0 or > n - 1, i.e. past
// -0.5 and n - 0.5), plus that mass put on the edge pixel, which the border
// repeats. Each tail is replaced by the Gaussian of the truncated normal's
// mean and variance, so every term is again a Gaussian (or a point: the
// edge pixel) that the sampler evaluates from the texture. (Cutting each
// tail in two pieces lowered the disagreement by 0.1-1.1 points on the
// border cases of tests/scene/test_point_sampler.cpp, for up to 16 terms a
// sample instead of 9.) Far from the edges (tail mass < 1e-3: under 0.26
// gray level whatever the edge contrast) only the first term is left.
int axisTerms(double x, double s2, int n, std::array<AxisTerm, 5>& t) {
  int k = 0;
  t[k++] = {1.0, x, s2};
  if (!(s2 > 0)) return k;
  const double sd = std::sqrt(s2);
  const double inf = std::numeric_limits<double>::infinity();
  // In deviations from x: the left tail is z < lo, the right one z > hi.
  const double lo = (-0.5 - x) / sd, hi = (n - 0.5 - x) / sd;
  const double kCut = 3.090232;  // Φ(-kCut) = 1e-3
  if (lo > -kCut) {
    const AxisTerm p = normalPiece(-inf, lo);
    t[k++] = {-p.weight, x + sd * p.mean, s2 * p.variance};
    t[k++] = {p.weight, 0.0, 0.0};
  }
  if (hi < kCut) {
    const AxisTerm p = normalPiece(hi, inf);
    t[k++] = {-p.weight, x + sd * p.mean, s2 * p.variance};
    t[k++] = {p.weight, n - 1.0, 0.0};
  }
  return k;
}

}  // namespace

float SmoothedPointSampler::gaussian(const double* g, double x, double y, double vx, double vy) const {
  const double a = g[0] * x + g[1] * y + g[2];
  const double b = g[3] * x + g[4] * y + g[5];
  const double c = g[6] * x + g[7] * y + g[8];
  if (!(c > 0)) return background_;
  const double inv = 1.0 / c;
  const double u = a * inv, v = b * inv;
  const double dudx = (g[0] - u * g[6]) * inv, dvdx = (g[3] - v * g[6]) * inv;
  const double dudy = (g[1] - u * g[7]) * inv, dvdy = (g[4] - v * g[7]) * inv;
  const bool minified = std::max(dudx * dudx + dvdx * dvdx, dudy * dudy + dvdy * dvdy) > 1.0;
  // Image covariance: the caller's Gaussian plus the renderer's pixel filter.
  const double pix = minified ? kPixelFilterVariance : 0.0;
  const double sx = vx + pix, sy = vy + pix;
  // Texture covariance A diag(sx, sy) Aᵀ (+ the renderer's bilinear
  // reconstruction when magnified), in base texels.
  const double U = upsample_;
  const double tex = minified ? 0.0 : kBilinearVariance;
  const double saa = U * U * (sx * dudx * dudx + sy * dudy * dudy + tex);
  const double sab = U * U * (sx * dudx * dvdx + sy * dudy * dvdy);
  const double sbb = U * U * (sx * dvdx * dvdx + sy * dvdy * dvdy + tex);
  const double mean = 0.5 * (saa + sbb);
  const double dev = std::sqrt(0.25 * (saa - sbb) * (saa - sbb) + sab * sab);
  const double l1 = mean + dev, l2 = std::max(mean - dev, 1e-12);
  const double ub = (u + 0.5) * U - 0.5, vb = (v + 0.5) * U - 0.5;
  const double r = l1 - l2;
  if (r <= 0.02 * l2) return isotropic(ub, vb, mean);
  // Major axis: eigenvector of the larger eigenvalue.
  double ex = sab, ey = l1 - saa;
  if (std::abs(ex) + std::abs(ey) < 1e-300 * (1 + l1)) ex = l1 - sbb, ey = sab;
  const double en = std::hypot(ex, ey);
  if (!(en > 0)) ex = 1, ey = 0;
  else ex /= en, ey /= en;
  const int n = std::clamp(static_cast<int>(std::ceil(std::sqrt(3.0 * r / l2))), 2, kMaxTaps);
  const double spread = std::sqrt(r);
  const TapTable& table = taps();
  float acc = 0;
  for (int i = 0; i < n; ++i) {
    const double t = spread * table.offset[static_cast<std::size_t>(n)][static_cast<std::size_t>(i)];
    acc += isotropic(ub + t * ex, vb + t * ey, l2);
  }
  return acc / static_cast<float>(n);
}

void SmoothedPointSampler::sample(const Pose& cMo, const std::vector<Eigen::Vector2d>& points, double sigma_px,
                                  Eigen::VectorXf& out, float outside_value) const {
  if (!(sigma_px >= 0) || !std::isfinite(sigma_px))
    throw std::invalid_argument("point sampler: sigma must be finite and non-negative");
  out.resize(static_cast<Eigen::Index>(points.size()));
  // H maps texture texels to image pixels; its inverse, image to texture.
  Eigen::Matrix3d P;
  P.col(0) = cMo.rotation().col(0);
  P.col(1) = cMo.rotation().col(1);
  P.col(2) = cMo.translation();
  const Eigen::Matrix3d G = (camera_.K() * P * texture_to_plane_).inverse();
  double g[9];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) g[3 * r + c] = G(r, c);
  const double s2 = sigma_px * sigma_px;
  std::array<AxisTerm, 5> tx, ty;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector2d& p = points[k];
    float& o = out[static_cast<Eigen::Index>(k)];
    if (!camera_.contains(p)) {
      o = outside_value;
      continue;
    }
    const double x = p.x(), y = p.y();
    // The Gaussian plus the bilinear read of the smoothed view between pixel centres.
    const double fx = x - std::floor(x), fy = y - std::floor(y);
    const double vx = s2 + fx * (1 - fx), vy = s2 + fy * (1 - fy);
    if (!border_) {
      o = gaussian(g, x, y, vx, vy);
      continue;
    }
    // The blur's kernel is separable and so is its border: the 2-D kernel is
    // the product of the two axes' terms (one term each away from the edges).
    const int nx = axisTerms(x, vx, camera_.width, tx), ny = axisTerms(y, vy, camera_.height, ty);
    double acc = 0;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j)
        acc += tx[static_cast<std::size_t>(i)].weight * ty[static_cast<std::size_t>(j)].weight *
               double(gaussian(g, tx[static_cast<std::size_t>(i)].mean, ty[static_cast<std::size_t>(j)].mean,
                               tx[static_cast<std::size_t>(i)].variance, ty[static_cast<std::size_t>(j)].variance));
    o = static_cast<float>(acc);
  }
}

}  // namespace invjac
