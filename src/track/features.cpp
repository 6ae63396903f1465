#include "invjac/track/features.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "sampling.hpp"
#include "avx2_kernels.hpp"

#include "invjac/core/statistics.hpp"

namespace invjac {

std::string toString(SampleLayout layout) { return layout == SampleLayout::Gradient ? "gradient" : "grid"; }

SampleLayout sampleLayoutFromString(const std::string& name) {
  if (name == "grid") return SampleLayout::Grid;
  if (name == "gradient") return SampleLayout::Gradient;
  throw std::invalid_argument("unknown sample layout \"" + name + "\" (expected grid or gradient)");
}

std::vector<Eigen::Vector2d> gridPoints(double width, double height, int count) {
  if (count < 9) throw std::invalid_argument("sample layout: need at least 9 points, got " + std::to_string(count));
  if (!(width > 0 && height > 0)) throw std::invalid_argument("sample layout: template size must be positive");
  // nx * ny ~ count with nx / ny ~ width / height.
  const int nx = std::max(3, static_cast<int>(std::lround(std::sqrt(count * width / height))));
  const int ny = std::max(3, static_cast<int>(std::lround(static_cast<double>(count) / nx)));
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(static_cast<std::size_t>(nx * ny));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) pts.emplace_back((i + 0.5) * width / nx, (j + 0.5) * height / ny);
  return pts;
}

std::vector<Eigen::Vector2d> interleavedGridPoints(double width, double height, int count) {
  const std::vector<Eigen::Vector2d> grid = gridPoints(width, height, count);
  // gridPoints puts nx x ny points at cell centres (i + 0.5) w / nx.
  const int nx = std::max(3, static_cast<int>(std::lround(std::sqrt(count * width / height))));
  const int ny = static_cast<int>(grid.size()) / nx;
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(static_cast<std::size_t>((nx - 1) * (ny - 1)));
  for (int j = 1; j < ny; ++j)
    for (int i = 1; i < nx; ++i) pts.emplace_back(i * width / nx, j * height / ny);
  return pts;
}

std::vector<Eigen::Vector2d> gradientPoints(const cv::Mat& template_image, int count) {
  if (count < 9) throw std::invalid_argument("sample layout: need at least 9 points, got " + std::to_string(count));
  if (template_image.empty()) throw std::invalid_argument("sample layout: empty template image");
  cv::Mat f, gx, gy, mag;
  template_image.convertTo(f, CV_32F);
  cv::GaussianBlur(f, f, cv::Size(3, 3), 0.8);
  cv::Sobel(f, gx, CV_32F, 1, 0, 3);
  cv::Sobel(f, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, mag);
  struct Cand {
    float g;
    int x, y;
  };
  std::vector<Cand> cands;
  // Keep away from the template's outline: the strongest gradients are often
  // the target's edge against a background that does not move with it.
  const int border = std::max(2, static_cast<int>(0.06 * std::min(mag.rows, mag.cols)));
  for (int y = border; y < mag.rows - border; ++y)
    for (int x = border; x < mag.cols - border; ++x) cands.push_back({mag.at<float>(y, x), x, y});
  std::stable_sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.g > b.g; });
  // Minimum spacing so that `count` points could tile the template about twice over.
  const double spacing = 0.5 * std::sqrt(static_cast<double>(mag.rows) * mag.cols / count);
  const int cell = std::max(1, static_cast<int>(spacing));
  const int gw = mag.cols / cell + 1, gh = mag.rows / cell + 1;
  std::vector<char> taken(static_cast<std::size_t>(gw * gh), 0);
  std::vector<Eigen::Vector2d> pts;
  for (const Cand& c : cands) {
    if (static_cast<int>(pts.size()) >= count) break;
    const int cx = c.x / cell, cy = c.y / cell;
    char& t = taken[static_cast<std::size_t>(cy * gw + cx)];
    if (t) continue;
    t = 1;
    // Pixel (x, y) of the rectified template is reference point (x + 0.5, y + 0.5).
    pts.emplace_back(c.x + 0.5, c.y + 0.5);
  }
  if (static_cast<int>(pts.size()) < count) {
    // A small template: fall back on the grid for the remainder.
    for (const auto& p : gridPoints(template_image.cols, template_image.rows, count - static_cast<int>(pts.size()) + 9))
      if (static_cast<int>(pts.size()) < count) pts.push_back(p);
  }
  return pts;
}

namespace {

// Bilinear lookup at (x, y), 0 <= x <= cols - 1, 0 <= y <= rows - 1.
template <typename T>
float bilinear(const unsigned char* data, std::size_t step, int x0max, int y0max, double x, double y) {
  const int x0 = std::min(static_cast<int>(x), x0max), y0 = std::min(static_cast<int>(y), y0max);
  const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
  const T* r0 = reinterpret_cast<const T*>(data + step * static_cast<std::size_t>(y0)) + x0;
  const T* r1 = reinterpret_cast<const T*>(data + step * static_cast<std::size_t>(y0 + 1)) + x0;
  const float top = static_cast<float>(r0[0]) + ax * (static_cast<float>(r0[1]) - static_cast<float>(r0[0]));
  const float bot = static_cast<float>(r1[0]) + ax * (static_cast<float>(r1[1]) - static_cast<float>(r1[0]));
  return top + ay * (bot - top);
}

// The bilinear lookup of one point through H, as sampleWarpedT does it:
// false when the point falls outside [0, W-1] x [0, H-1] (or behind).
template <typename T>
bool samplePoint(const unsigned char* data, std::size_t step, const double* h, double xmax, double ymax, int x0max,
                 int y0max, double px, double py, float& v) {
  const double w = h[6] * px + h[7] * py + h[8];
  const double iw = 1.0 / w;
  const double x = (h[0] * px + h[1] * py + h[2]) * iw;
  const double y = (h[3] * px + h[4] * py + h[5]) * iw;
  if (!(w > 0 && x >= 0 && y >= 0 && x <= xmax && y <= ymax)) return false;
  v = bilinear<T>(data, step, x0max, y0max, x, y);
  return true;
}

// Points outside take the mean of those inside (128 when none is), so
// they add no contrast.
void fillOutside(Eigen::VectorXf& out, const char* inside_flags, int inside) {
  const Eigen::Index m = out.size();
  if (inside >= m) return;
  double sum = 0;
  for (Eigen::Index k = 0; k < m; ++k)
    if (inside_flags[k]) sum += static_cast<double>(out(k));
  const float fill = inside > 0 ? static_cast<float>(sum / inside) : 128.0f;
  for (Eigen::Index k = 0; k < m; ++k)
    if (!inside_flags[k]) out(k) = fill;
}

// Whether every byte offset into the image fits an int (the four-point
// paths compute offsets in 32-bit lanes).
bool fitsInt(const cv::Mat& image) {
  return static_cast<double>(image.step) * (image.rows + 1) < static_cast<double>(std::numeric_limits<int>::max());
}

// Runs the kernels over m points, marking in `inside` those inside: eight
// points at a time where AVX2 is in use, four after that or where eight
// declined, one by one where four declined and for the rest; without simd,
// one by one throughout. A group kernel takes the points from index j on
// and returns false, with nothing written, when it declines them (one
// falls outside). Returns how many are inside.
template <class Eight, class Four, class One>
int inGroups(Eigen::Index m, bool simd, const Eight& eight, const Four& four, const One& one, char* inside) {
  int count = 0;
  const auto group = [&](const auto& kernel, Eigen::Index j, int n) {
    if (!kernel(j)) return false;
    std::memset(inside + j, 1, static_cast<std::size_t>(n));
    count += n;
    return true;
  };
  const auto single = [&](Eigen::Index j) { count += inside[j] = one(j) ? 1 : 0; };
  const auto fours = [&](Eigen::Index j) {
    if (!group(four, j, 4))
      for (Eigen::Index i = j; i < j + 4; ++i) single(i);
  };
  Eigen::Index k = 0;
  if (simd) {
    if (useAvx2())
      for (; k + 8 <= m; k += 8)
        if (!group(eight, k, 8)) {
          fours(k);
          fours(k + 4);
        }
    for (; k + 4 <= m; k += 4) fours(k);
  }
  for (; k < m; ++k) single(k);
  return count;
}

// The points are read as x, y, x, y, ... doubles.
static_assert(sizeof(Eigen::Vector2d) == 2 * sizeof(double), "Eigen::Vector2d must be two packed doubles");

#if CV_SIMD128_64F
// Four points at once for an 8-bit image, with the very operations of
// samplePoint in the same order (this file is built without fused
// multiply-adds, CMakeLists.txt), so the values are the same to the bit. False, with nothing
// written, when any of the four falls outside: the caller takes them one
// by one. The mapping runs two points per register in double; the four
// pixel pairs are gathered as 16-bit loads and interpolated in float.
bool sampleFourU8(const unsigned char* data, int step, const double* h, double xmax, double ymax, int x0max,
                  int y0max, const double* p, float* out) {
  using namespace cv;
  v_float64x2 xa, ya, xb, yb;
  v_load_deinterleave(p, xa, ya);
  v_load_deinterleave(p + 4, xb, yb);
  const auto at = [h](int i) { return v_setall_f64(h[i]); };
  const v_float64x2 wa = at(6) * xa + at(7) * ya + at(8), wb = at(6) * xb + at(7) * yb + at(8);
  const v_float64x2 one = v_setall_f64(1.0), iwa = one / wa, iwb = one / wb;
  const v_float64x2 Xa = (at(0) * xa + at(1) * ya + at(2)) * iwa, Xb = (at(0) * xb + at(1) * yb + at(2)) * iwb;
  const v_float64x2 Ya = (at(3) * xa + at(4) * ya + at(5)) * iwa, Yb = (at(3) * xb + at(4) * yb + at(5)) * iwb;
  const v_float64x2 zero = v_setzero_f64(), vxmax = v_setall_f64(xmax), vymax = v_setall_f64(ymax);
  const auto ok = [&](const v_float64x2& w, const v_float64x2& x, const v_float64x2& y) {
    return v_check_all((w > zero) & (x >= zero) & (y >= zero) & (x <= vxmax) & (y <= vymax));
  };
  if (!ok(wa, Xa, Ya) || !ok(wb, Xb, Yb)) return false;
  const v_int32x4 xi = v_min(v_combine_low(v_trunc(Xa), v_trunc(Xb)), v_setall_s32(x0max));
  const v_int32x4 yi = v_min(v_combine_low(v_trunc(Ya), v_trunc(Yb)), v_setall_s32(y0max));
  const v_float32x4 ax = v_cvt_f32(Xa - v_cvt_f64(xi), Xb - v_cvt_f64_high(xi));
  const v_float32x4 ay = v_cvt_f32(Ya - v_cvt_f64(yi), Yb - v_cvt_f64_high(yi));
  alignas(16) int offset[4];
  v_store_aligned(offset, yi * v_setall_s32(step) + xi);
  alignas(16) unsigned top_pair[4], bottom_pair[4];
  for (int j = 0; j < 4; ++j) {
    std::uint16_t a, b;
    std::memcpy(&a, data + offset[j], 2);
    std::memcpy(&b, data + offset[j] + step, 2);
    top_pair[j] = a;
    bottom_pair[j] = b;
  }
  // Little-endian pairs: the left pixel in the low byte.
  const v_uint32x4 t = v_load_aligned(top_pair), b = v_load_aligned(bottom_pair), low = v_setall_u32(255);
  const auto gray = [](const v_uint32x4& u) { return v_cvt_f32(v_reinterpret_as_s32(u)); };
  const v_float32x4 t0 = gray(t & low), t1 = gray(t >> 8), b0 = gray(b & low), b1 = gray(b >> 8);
  const v_float32x4 top = t0 + ax * (t1 - t0), bottom = b0 + ax * (b1 - b0);
  v_store(out, top + ay * (bottom - top));
  return true;
}
#endif

template <typename T>
double sampleWarpedT(const cv::Mat& image, const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& points,
                     Eigen::VectorXf& out, std::vector<char>& in) {
  const Eigen::Index m = static_cast<Eigen::Index>(points.size());
  out.resize(m);
  in.resize(static_cast<std::size_t>(m));
  // Bilinear lookup with pixel centres at integers; inside means
  // [0, W-1] x [0, H-1]. The tracker's inner loop: H's entries row by row,
  // one reciprocal per point, row pointers from the step.
  const double h[9] = {H(0, 0), H(0, 1), H(0, 2), H(1, 0), H(1, 1), H(1, 2), H(2, 0), H(2, 1), H(2, 2)};
  const double xmax = image.cols - 1, ymax = image.rows - 1;
  const int x0max = image.cols - 2, y0max = image.rows - 2;
  const unsigned char* data = image.data;
  const std::size_t step = image.step;
  const double* p = m > 0 ? points.front().data() : nullptr;  // x, y, x, y, ...
  float* o = out.data();
  char* f = in.data();
  const auto one = [&](Eigen::Index j) {
    return samplePoint<T>(data, step, h, xmax, ymax, x0max, y0max, p[2 * j], p[2 * j + 1], o[j]);
  };
  const int inside = [&] {
#if CV_SIMD128_64F
    if constexpr (std::is_same_v<T, unsigned char>) {
      const int istep = static_cast<int>(step);
      const auto eight = [&](Eigen::Index j) {
        return sampleEightAvx2(data, istep, h, xmax, ymax, x0max, y0max, p + 2 * j, o + j);
      };
      const auto four = [&](Eigen::Index j) {
        return sampleFourU8(data, istep, h, xmax, ymax, x0max, y0max, p + 2 * j, o + j);
      };
      return inGroups(m, fitsInt(image), eight, four, one, f);
    }
#endif
    const auto none = [](Eigen::Index) { return false; };
    return inGroups(m, false, none, none, one, f);
  }();
  fillOutside(out, f, inside);
  return m > 0 ? static_cast<double>(inside) / static_cast<double>(m) : 0.0;
}


// The value and the gradient of one point, as sampleWarpedGradientT does
// it: false when the point falls within a pixel of the border (or behind).
template <typename T>
bool gradientPoint(const cv::Mat& image, const double* h, double xmax, double ymax, int x0max, int y0max, double px,
                   double py, float& value, float& dx, float& dy) {
  const double w = h[6] * px + h[7] * py + h[8];
  const double iw = 1.0 / w;
  const double x = (h[0] * px + h[1] * py + h[2]) * iw;
  const double y = (h[3] * px + h[4] * py + h[5]) * iw;
  if (!(w > 0 && x >= 1 && y >= 1 && x <= xmax && y <= ymax)) return false;
  // The value and its four neighbours one pixel away (the central
  // differences) share one 4 x 4 neighbourhood: rows y0 - 1 .. y0 + 2,
  // columns x0 - 1 .. x0 + 2.
  const int x0 = std::min(static_cast<int>(x), x0max), y0 = std::min(static_cast<int>(y), y0max);
  const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
  const T* rows[4];
  for (int r = 0; r < 4; ++r) rows[r] = image.ptr<T>(y0 - 1 + r) + x0;
  auto lookup = [&](int r, int c) {  // bilinear with its top-left pixel at (y0 - 1 + r, x0 + c)
    const float a = static_cast<float>(rows[r][c]), b = static_cast<float>(rows[r][c + 1]);
    const float e = static_cast<float>(rows[r + 1][c]), f = static_cast<float>(rows[r + 1][c + 1]);
    const float top = a + ax * (b - a), bottom = e + ax * (f - e);
    return top + ay * (bottom - top);
  };
  value = lookup(1, 0);
  // Central differences one pixel apart, then the chain rule through H.
  const double gx = 0.5 * static_cast<double>(lookup(1, 1) - lookup(1, -1));
  const double gy = 0.5 * static_cast<double>(lookup(2, 0) - lookup(0, 0));
  dx = static_cast<float>((gx * (h[0] - x * h[6]) + gy * (h[3] - y * h[6])) * iw);
  dy = static_cast<float>((gx * (h[1] - x * h[7]) + gy * (h[4] - y * h[7])) * iw);
  return true;
}

#if CV_SIMD128_64F
// gradientPoint for four points of an 8-bit image at once, to the bit (as
// sampleFourU8 does for the value alone); false, with nothing written,
// when any of the four falls near the border.
bool gradientFourU8(const unsigned char* data, int step, const double* h, double xmax, double ymax, int x0max,
                    int y0max, const double* p, float* value, float* dx, float* dy) {
  using namespace cv;
  v_float64x2 px[2], py[2];
  v_load_deinterleave(p, px[0], py[0]);
  v_load_deinterleave(p + 4, px[1], py[1]);
  const auto at = [h](int i) { return v_setall_f64(h[i]); };
  const v_float64x2 one = v_setall_f64(1.0), zero = v_setzero_f64(), vxmax = v_setall_f64(xmax),
                    vymax = v_setall_f64(ymax);
  v_float64x2 iw[2], x[2], y[2];
  for (int i = 0; i < 2; ++i) {
    const v_float64x2 w = at(6) * px[i] + at(7) * py[i] + at(8);
    iw[i] = one / w;
    x[i] = (at(0) * px[i] + at(1) * py[i] + at(2)) * iw[i];
    y[i] = (at(3) * px[i] + at(4) * py[i] + at(5)) * iw[i];
    if (!v_check_all((w > zero) & (x[i] >= one) & (y[i] >= one) & (x[i] <= vxmax) & (y[i] <= vymax))) return false;
  }
  const v_int32x4 xi = v_min(v_combine_low(v_trunc(x[0]), v_trunc(x[1])), v_setall_s32(x0max));
  const v_int32x4 yi = v_min(v_combine_low(v_trunc(y[0]), v_trunc(y[1])), v_setall_s32(y0max));
  const v_float32x4 ax = v_cvt_f32(x[0] - v_cvt_f64(xi), x[1] - v_cvt_f64_high(xi));
  const v_float32x4 ay = v_cvt_f32(y[0] - v_cvt_f64(yi), y[1] - v_cvt_f64_high(yi));
  alignas(16) int offset[4];
  v_store_aligned(offset, yi * v_setall_s32(step) + xi);
  // Row r of the 4 x 4 neighbourhood, columns x0 - 1 .. x0 + 2, one 32-bit
  // word per point (little-endian: the leftmost pixel in the low byte).
  v_float32x4 g[4][4];
  for (int r = 0; r < 4; ++r) {
    alignas(16) std::uint32_t word[4];
    for (int j = 0; j < 4; ++j) std::memcpy(&word[j], data + offset[j] + (r - 1) * step - 1, 4);
    const v_uint32x4 u = v_load_aligned(word), low = v_setall_u32(255);
    for (int c = 0; c < 4; ++c) g[r][c] = v_cvt_f32(v_reinterpret_as_s32((u >> (8 * c)) & low));
  }
  // As gradientPoint's lookup(r, c), with column c + 1 of g for its c.
  const auto lookup = [&](int r, int c) {
    const v_float32x4 &a = g[r][c + 1], &b = g[r][c + 2], &e = g[r + 1][c + 1], &f = g[r + 1][c + 2];
    const v_float32x4 top = a + ax * (b - a), bottom = e + ax * (f - e);
    return top + ay * (bottom - top);
  };
  v_store(value, lookup(1, 0));
  const v_float32x4 across = lookup(1, 1) - lookup(1, -1), down = lookup(2, 0) - lookup(0, 0);
  const v_float64x2 half = v_setall_f64(0.5);
  const v_float64x2 gx[2] = {half * v_cvt_f64(across), half * v_cvt_f64_high(across)};
  const v_float64x2 gy[2] = {half * v_cvt_f64(down), half * v_cvt_f64_high(down)};
  v_float64x2 ddx[2], ddy[2];
  for (int i = 0; i < 2; ++i) {
    ddx[i] = (gx[i] * (at(0) - x[i] * at(6)) + gy[i] * (at(3) - y[i] * at(6))) * iw[i];
    ddy[i] = (gx[i] * (at(1) - x[i] * at(7)) + gy[i] * (at(4) - y[i] * at(7))) * iw[i];
  }
  v_store(dx, v_cvt_f32(ddx[0], ddx[1]));
  v_store(dy, v_cvt_f32(ddy[0], ddy[1]));
  return true;
}
#endif

template <typename T>
double sampleWarpedGradientT(const cv::Mat& image, const Eigen::Matrix3d& H,
                             const std::vector<Eigen::Vector2d>& points, Eigen::VectorXf& out,
                             Eigen::VectorXf& dx, Eigen::VectorXf& dy, std::vector<char>& in) {
  const Eigen::Index m = static_cast<Eigen::Index>(points.size());
  out.resize(m);
  dx.resize(m);
  dy.resize(m);
  in.resize(static_cast<std::size_t>(m));
  // Inside means a pixel of margin for the differences.
  const double h[9] = {H(0, 0), H(0, 1), H(0, 2), H(1, 0), H(1, 1), H(1, 2), H(2, 0), H(2, 1), H(2, 2)};
  const double xmax = image.cols - 2, ymax = image.rows - 2;
  const int x0max = image.cols - 3, y0max = image.rows - 3;
  const double* p = m > 0 ? points.front().data() : nullptr;  // x, y, x, y, ...
  char* f = in.data();
  const auto one = [&](Eigen::Index k) {
    if (gradientPoint<T>(image, h, xmax, ymax, x0max, y0max, p[2 * k], p[2 * k + 1], out(k), dx(k), dy(k)))
      return true;
    dx(k) = dy(k) = 0;
    return false;
  };
  const int inside = [&] {
#if CV_SIMD128_64F
    if constexpr (std::is_same_v<T, unsigned char>) {
      const unsigned char* data = image.data;
      const int step = static_cast<int>(image.step);
      const auto eight = [&](Eigen::Index j) {
        return gradientEightAvx2(data, step, h, xmax, ymax, x0max, y0max, p + 2 * j, out.data() + j, dx.data() + j,
                                 dy.data() + j);
      };
      const auto four = [&](Eigen::Index j) {
        return gradientFourU8(data, step, h, xmax, ymax, x0max, y0max, p + 2 * j, out.data() + j, dx.data() + j,
                              dy.data() + j);
      };
      return inGroups(m, fitsInt(image), eight, four, one, f);
    }
#endif
    const auto none = [](Eigen::Index) { return false; };
    return inGroups(m, false, none, none, one, f);
  }();
  fillOutside(out, f, inside);
  return m > 0 ? static_cast<double>(inside) / static_cast<double>(m) : 0.0;
}

}  // namespace

double sampleWarpedGradient(const cv::Mat& image, const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& points,
                            Eigen::VectorXf& out, Eigen::VectorXf& dx, Eigen::VectorXf& dy,
                            std::vector<char>& inside) {
  if (image.empty() || image.channels() != 1 || image.rows < 4 || image.cols < 4)
    throw std::invalid_argument("sampleWarpedGradient: expected a single-channel image of at least 4 x 4 pixels");
  if (image.depth() == CV_8U) return sampleWarpedGradientT<unsigned char>(image, H, points, out, dx, dy, inside);
  if (image.depth() == CV_32F) return sampleWarpedGradientT<float>(image, H, points, out, dx, dy, inside);
  throw std::invalid_argument("sampleWarpedGradient: image must be CV_8UC1 or CV_32FC1");
}

double sampleWarped(const cv::Mat& image, const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& points,
                    Eigen::VectorXf& out, std::vector<char>* inside) {
  // The projective mapping is fused with the bilinear lookup: this is the
  // tracker's inner loop, run for every point of every iteration.
  if (image.empty() || image.channels() != 1 || image.rows < 2 || image.cols < 2)
    throw std::invalid_argument("sampleWarped: expected a non-empty single-channel image");
  std::vector<char> local;
  std::vector<char>& in = inside ? *inside : local;
  if (image.depth() == CV_8U) return sampleWarpedT<unsigned char>(image, H, points, out, in);
  if (image.depth() == CV_32F) return sampleWarpedT<float>(image, H, points, out, in);
  throw std::invalid_argument("sampleWarped: image must be CV_8UC1 or CV_32FC1");
}

bool normalizeFeatures(Eigen::VectorXf& x) {
  if (x.size() == 0) return false;
  const float mean = x.mean();
  x.array() -= mean;
  const float var = x.squaredNorm() / static_cast<float>(x.size());
  if (!(var > 1e-8f)) {
    x.setZero();
    return false;
  }
  x /= std::sqrt(var);
  return true;
}

double normalizedCorrelation(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  if (a.size() != b.size() || a.size() == 0) return 0.0;
  const Eigen::ArrayXd da = a.cast<double>().array() - a.cast<double>().mean();
  const Eigen::ArrayXd db = b.cast<double>().array() - b.cast<double>().mean();
  const double na = std::sqrt((da * da).sum()), nb = std::sqrt((db * db).sum());
  if (!(na > 1e-9 && nb > 1e-9)) return 0.0;
  return (da * db).sum() / (na * nb);
}

namespace {

// The upper median of absolute differences: nth_element on all the
// samples was a tenth of the tracker's time (the robust correlation runs on
// every candidate of every frame).
float upperMedianOfAbs(const Eigen::ArrayXf& r) {
  std::vector<float> values(r.data(), r.data() + r.size()), scratch;
  return upperMedianOfNonNegative(values, scratch);
}

// Residuals up to this agree with the template: 3 robust sigmas (MAD),
// never below 0.3 (a perfect match has no spread to scale by).
float agreementLimit(const Eigen::ArrayXf& r) {
  return std::max(0.3f, 3.0f * kMadToSigma<float> * upperMedianOfAbs(r));
}

// Of the salient samples (|nb| >= 1), the share that agree (below).
double salientShare(const Eigen::VectorXf& nb, const Eigen::ArrayXf& r, float limit) {
  int salient = 0, agree = 0;
  // A salient sample agrees when its difference is within the limit or
  // within half its own contrast: on a sharp, mostly flat template matched
  // right, the limit falls to its floor and edge samples differ by more
  // than that from interpolation alone (a disc missed differs by all of it).
  for (Eigen::Index k = 0; k < nb.size(); ++k)
    if (std::abs(nb(k)) >= 1.0f) {
      ++salient;
      agree += r(k) <= std::max(limit, 0.5f * std::abs(nb(k)));
    }
  return salient > 0 ? static_cast<double>(agree) / salient : 1.0;
}

}  // namespace

double robustCorrelation(const Eigen::VectorXf& a, const Eigen::VectorXf& b, double* inlier_share,
                         double* salient_agreement) {
  if (inlier_share) *inlier_share = 0;
  if (salient_agreement) *salient_agreement = 1.0;
  if (a.size() != b.size() || a.size() < 16) return normalizedCorrelation(a, b);
  Eigen::VectorXf na = a, nb = b;
  if (!normalizeFeatures(na) || !normalizeFeatures(nb)) {
    if (salient_agreement) *salient_agreement = 0.0;
    return 0.0;
  }
  const Eigen::ArrayXf r = (na - nb).array().abs();
  const float limit = agreementLimit(r);
  if (salient_agreement) *salient_agreement = salientShare(nb, r, limit);
  Eigen::VectorXf ia(a.size()), ib(b.size());
  Eigen::Index n = 0;
  for (Eigen::Index k = 0; k < a.size(); ++k)
    if (r(k) <= limit) {
      ia(n) = a(k);
      ib(n) = b(k);
      ++n;
    }
  if (inlier_share) *inlier_share = static_cast<double>(n) / static_cast<double>(a.size());
  return normalizedCorrelation(ia.head(n), ib.head(n));
}

double salientAgreement(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  if (a.size() != b.size() || a.size() < 16) return 1.0;
  Eigen::VectorXf na = a, nb = b;
  if (!normalizeFeatures(na) || !normalizeFeatures(nb)) return 0.0;
  const Eigen::ArrayXf r = (na - nb).array().abs();
  return salientShare(nb, r, agreementLimit(r));
}

cv::Mat rectifyTemplate(const cv::Mat& image, const Eigen::Matrix3d& H, int width, int height) {
  if (width < 2 || height < 2) throw std::invalid_argument("rectifyTemplate: template must be at least 2 x 2");
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(static_cast<std::size_t>(width * height));
  // Pixel (u, v) covers reference [u, u+1] x [v, v+1]; sample at its centre.
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) pts.emplace_back(u + 0.5, v + 0.5);
  Eigen::VectorXf vals;
  sampleWarped(image, H, pts, vals);
  cv::Mat out(height, width, CV_32F);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) out.at<float>(v, u) = vals(v * width + u);
  return out;
}

}  // namespace invjac
