#include "template_pyramid.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <type_traits>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include "invjac/track/features.hpp"
#include "invjac/track/homography.hpp"
#include "invjac/track/learning.hpp"
#include "sampling.hpp"
#include "avx2_kernels.hpp"

namespace invjac {

namespace {

// One row of the 2 x 2 box average of 8-bit rows a and b into o (n
// outputs), rounded to nearest: 16 outputs at a time with OpenCV's
// universal intrinsics (SSE2 / NEON, little-endian), the rest one by one. Halving the
// template's neighbourhood is redone on every aligned frame (about 0.3
// megapixel at 720p), too much for a scalar loop.
void halveRow(const uchar* a, const uchar* b, uchar* o, int n) {
  int x = useAvx2() ? halveRowAvx2(a, b, o, n) : 0;
#if CV_SIMD128
  // Eight pixel pairs per 16-bit lane view of 16 bytes: the left pixel is
  // the lane's low byte, the right one its high byte (little-endian), so a
  // mask and a shift split them without shuffles.
  const cv::v_uint16x8 low = cv::v_setall_u16(0xFF), two = cv::v_setall_u16(2);
  const auto pairSums = [&](const uchar* row) {
    const cv::v_uint16x8 u = cv::v_reinterpret_as_u16(cv::v_load(row));
    return (u & low) + (u >> 8);
  };
  for (; x + 16 <= n; x += 16) {
    const cv::v_uint16x8 left = (pairSums(a + 2 * x) + pairSums(b + 2 * x) + two) >> 2;
    const cv::v_uint16x8 right = (pairSums(a + 2 * x + 16) + pairSums(b + 2 * x + 16) + two) >> 2;
    cv::v_store(o + x, cv::v_pack(left, right));
  }
#endif
  for (; x < n; ++x) o[x] = static_cast<uchar>((a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1] + 2) >> 2);
}

// The 2 x 2 box average of `in` (its size halved, rounded down), in its own
// depth: what cv::resize with INTER_AREA gives for exactly one half, without
// OpenCV's thread pool, whose dispatch costs more than halving a template's
// neighbourhood.
template <typename T>
cv::Mat halveAs(const cv::Mat& in) {
  cv::Mat out(in.rows / 2, in.cols / 2, in.type());
  for (int y = 0; y < out.rows; ++y) {
    const T* a = in.ptr<T>(2 * y);
    const T* b = in.ptr<T>(2 * y + 1);
    T* o = out.ptr<T>(y);
    if constexpr (std::is_same_v<T, uchar>) {
      halveRow(a, b, o, out.cols);
    } else {
      for (int x = 0; x < out.cols; ++x) o[x] = 0.25f * (a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1]);
    }
  }
  return out;
}

cv::Mat halve(const cv::Mat& in) { return in.depth() == CV_8U ? halveAs<uchar>(in) : halveAs<float>(in); }

}  // namespace

FramePyramid framePyramid(const cv::Mat& frame, const Eigen::Matrix3d& H, double width, double height, int halvings) {
  FramePyramid p;
  if (halvings < 1) return p;
  const Corners q = applyHomography(H, rectangleQuad(width, height));
  double x_lo = q[0].x(), x_hi = x_lo, y_lo = q[0].y(), y_hi = y_lo;
  for (const Eigen::Vector2d& c : q) {
    if (!c.allFinite()) return p;
    x_lo = std::min(x_lo, c.x());
    x_hi = std::max(x_hi, c.x());
    y_lo = std::min(y_lo, c.y());
    y_hi = std::max(y_hi, c.y());
  }
  // Room for what the coarse octaves may move the corners by.
  const double margin = 8 + 0.25 * std::max(x_hi - x_lo, y_hi - y_lo);
  if (!(x_hi - x_lo < 4.0 * frame.cols && y_hi - y_lo < 4.0 * frame.rows)) return p;  // a runaway estimate
  const int f = 1 << halvings;
  const int x0 = std::clamp(static_cast<int>(std::floor(x_lo - margin)), 0, frame.cols);
  const int y0 = std::clamp(static_cast<int>(std::floor(y_lo - margin)), 0, frame.rows);
  const int x1 = std::clamp(static_cast<int>(std::ceil(x_hi + margin)) + 1, 0, frame.cols);
  const int y1 = std::clamp(static_cast<int>(std::ceil(y_hi + margin)) + 1, 0, frame.rows);
  // Whole 2 x 2 blocks at every halving, and at least 8 x 8 pixels at the
  // coarsest (a template mostly out of the frame has no coarse octave).
  const int w = (x1 - x0) / f * f, h = (y1 - y0) / f * f;
  if (w < 8 * f || h < 8 * f) return p;
  cv::Mat level = frame(cv::Rect(x0, y0, w, h));
  for (int i = 1; i <= halvings; ++i) {
    const cv::Mat half = halve(level);
    // Pixel j of a level halved i times averages frame pixels from
    // x0 + j 2^i on: its centre is x0 + j 2^i + (2^i - 1) / 2.
    const double s = 1 << i;
    Eigen::Matrix3d T;
    T << 1 / s, 0, -(x0 + 0.5 * (s - 1)) / s, 0, 1 / s, -(y0 + 0.5 * (s - 1)) / s, 0, 0, 1;
    p.images.push_back(half);
    p.to_octave.push_back(T);
    level = half;
  }
  return p;
}

TemplateOctave templateOctave(const cv::Mat& rectified, int halvings, const Eigen::Matrix3d& H_template,
                              int frame_cols, int frame_rows) {
  cv::Mat t = rectified;
  for (int i = 0; i < halvings; ++i) cv::resize(t, t, cv::Size(t.cols / 2, t.rows / 2), 0, 0, cv::INTER_AREA);
  TemplateOctave o;
  o.sx = static_cast<double>(rectified.cols) / t.cols;
  o.sy = static_cast<double>(rectified.rows) / t.rows;
  // Central differences across, smoothed along (Sobel / 8: a derivative per
  // octave pixel), over the octave pixel's size in reference px.
  cv::Sobel(t, o.gx, CV_32F, 1, 0, 3, 1.0 / (8.0 * o.sx), 0, cv::BORDER_REPLICATE);
  cv::Sobel(t, o.gy, CV_32F, 0, 1, 3, 1.0 / (8.0 * o.sy), 0, cv::BORDER_REPLICATE);
  std::vector<Eigen::Vector2d> centres;
  centres.reserve(static_cast<std::size_t>(t.rows * t.cols));
  for (int v = 0; v < t.rows; ++v)
    for (int u = 0; u < t.cols; ++u) centres.emplace_back((u + 0.5) * o.sx, (v + 0.5) * o.sy);
  const std::vector<char> in = insideFrame(H_template, centres, frame_cols, frame_rows, 0.0);
  cv::Mat outside(t.rows, t.cols, CV_8U);
  for (int v = 0; v < t.rows; ++v)
    for (int u = 0; u < t.cols; ++u) outside.at<unsigned char>(v, u) = in[static_cast<std::size_t>(v * t.cols + u)] ? 0 : 255;
  if (cv::countNonZero(outside) > 0) {
    cv::dilate(outside, outside, cv::Mat(), cv::Point(-1, -1), 2);
    o.gx.setTo(0.0f, outside);
    o.gy.setTo(0.0f, outside);
  }
  return o;
}

void TemplateOctave::gradientAt(const std::vector<Eigen::Vector2d>& points, Eigen::VectorXf& dx,
                                Eigen::VectorXf& dy) const {
  Eigen::Matrix3d to_pixel;
  to_pixel << 1 / sx, 0, -0.5, 0, 1 / sy, -0.5, 0, 0, 1;
  sampleWarped(gx, to_pixel, points, dx);
  sampleWarped(gy, to_pixel, points, dy);
}

std::vector<Eigen::Vector2d> strongestGradientPoints(const TemplateOctave& octave, int count, int candidates,
                                                     const Eigen::Vector4d& area) {
  // A regular grid covers every edge evenly: on a weakly textured template
  // (a few blurred discs) the strongest pixels alone cluster on some edges,
  // and their optimum wanders by pixels from the one of all the pixels;
  // flat points only add noise.
  const double W = octave.gx.cols, H = octave.gx.rows;
  const bool whole = area.isZero();
  // The area in octave pixels (x0, y0, x1, y1).
  const double ax0 = whole ? 0 : area(0) / octave.sx, ay0 = whole ? 0 : area(1) / octave.sy;
  const double ax1 = whole ? W : area(2) / octave.sx, ay1 = whole ? H : area(3) / octave.sy;
  std::vector<Eigen::Vector2d> grid = gridPoints(ax1 - ax0, ay1 - ay0, count * std::max(1, candidates));
  for (Eigen::Vector2d& g : grid) g += Eigen::Vector2d(ax0, ay0);
  std::vector<std::size_t> order(grid.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (static_cast<int>(grid.size()) > count) {
    std::vector<float> mag(grid.size());
    for (std::size_t k = 0; k < grid.size(); ++k) {
      // Octave point (x, y) is pixel (x - 0.5, y - 0.5): the nearest pixel is floor(x).
      const int x = std::clamp(static_cast<int>(grid[k].x()), 0, octave.gx.cols - 1);
      const int y = std::clamp(static_cast<int>(grid[k].y()), 0, octave.gx.rows - 1);
      mag[k] = std::hypot(octave.gx.at<float>(y, x), octave.gy.at<float>(y, x));
    }
    std::stable_sort(order.begin(), order.end(), [&mag](std::size_t a, std::size_t b) { return mag[a] > mag[b]; });
    order.resize(static_cast<std::size_t>(count));
    std::sort(order.begin(), order.end());  // raster order: cache-friendly sampling
  }
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(order.size());
  for (std::size_t k : order) pts.emplace_back(grid[k].x() * octave.sx, grid[k].y() * octave.sy);
  return pts;
}

}  // namespace invjac
