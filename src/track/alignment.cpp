#include "invjac/track/alignment.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "sampling.hpp"

#include "invjac/core/statistics.hpp"
#include "invjac/track/features.hpp"
#include "invjac/track/learning.hpp"

namespace invjac {

namespace {

Eigen::Matrix3d updateHomography(const Eigen::Matrix<double, 8, 1>& p) {
  Eigen::Matrix3d W;
  W << 1 + p(0), p(1), p(2), p(3), 1 + p(4), p(5), p(6), p(7), 1;
  return W;
}

// The `count` points of a dense grid (candidates per point) with the
// strongest template gradient. A regular grid covers every edge evenly: on
// a weakly textured template (a few blurred discs) the strongest pixels
// alone cluster on some edges, and their optimum wanders by pixels from
// the one of all the pixels; flat points only add noise.
std::vector<Eigen::Vector2d> alignmentPoints(const cv::Mat& gx, const cv::Mat& gy, int count, int candidates) {
  const std::vector<Eigen::Vector2d> grid = gridPoints(gx.cols, gx.rows, count * std::max(1, candidates));
  if (static_cast<int>(grid.size()) <= count) return grid;
  std::vector<float> mag(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    // Reference point (x, y) is pixel (x - 0.5, y - 0.5): the nearest pixel is floor(x).
    const int x = std::min(gx.cols - 1, static_cast<int>(grid[k].x()));
    const int y = std::min(gx.rows - 1, static_cast<int>(grid[k].y()));
    mag[k] = std::hypot(gx.at<float>(y, x), gy.at<float>(y, x));
  }
  std::vector<std::size_t> order(grid.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(order.size()),
                   [&mag](std::size_t a, std::size_t b) { return mag[a] > mag[b]; });
  order.resize(static_cast<std::size_t>(count));
  std::sort(order.begin(), order.end());  // raster order: cache-friendly sampling
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(order.size());
  for (std::size_t k : order) pts.push_back(grid[k]);
  return pts;
}

}  // namespace

InverseCompositionalAligner::InverseCompositionalAligner(const cv::Mat& frame, const Eigen::Matrix3d& H_template,
                                                         int width, int height, const AlignmentOptions& options)
    : options_(options) {
  if (width < 8 || height < 8) throw std::invalid_argument("alignment: the template must be at least 8 x 8 pixels");
  if (options.points < 9 || options.max_iterations < 1 || options.candidates < 1)
    throw std::invalid_argument("alignment: need at least 9 points, 1 candidate per point and 1 iteration");
  cv::Mat t, gx, gy;
  rectifyTemplate(frame, H_template, width, height).convertTo(t, CV_32F);
  // Central differences across, smoothed along (Sobel / 8: a derivative per pixel).
  cv::Sobel(t, gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  cv::Sobel(t, gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  // A template across the frame's border: the rectified template is a fill
  // value outside the frame, with a false edge along it. Points whose 3 x 3
  // gradient support reaches outside carry no gradient and are left out.
  {
    std::vector<Eigen::Vector2d> centres;
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) centres.emplace_back(u + 0.5, v + 0.5);
    const std::vector<char> in = insideFrame(H_template, centres, frame.cols, frame.rows, 0.0);
    cv::Mat outside(height, width, CV_8U);
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) outside.at<unsigned char>(v, u) = in[static_cast<std::size_t>(v * width + u)] ? 0 : 255;
    if (cv::countNonZero(outside) > 0) {
      cv::dilate(outside, outside, cv::Mat(), cv::Point(-1, -1), 2);
      gx.setTo(0.0f, outside);
      gy.setTo(0.0f, outside);
    }
    full_.points = alignmentPoints(gx, gy, options.points, options.candidates);
    const std::vector<char> kept = insideFrame(H_template, full_.points, frame.cols, frame.rows, 1.0);
    std::vector<Eigen::Vector2d> inside_points;
    for (std::size_t k = 0; k < full_.points.size(); ++k)
      if (kept[k]) inside_points.push_back(full_.points[k]);
    full_.points.swap(inside_points);
  }
  if (full_.points.size() < 9) throw std::invalid_argument("alignment: fewer than 9 template points inside the frame");

  const double W = width, H = height;
  s_ = 0.5 * std::max(W, H);
  N_ << 1 / s_, 0, -0.5 * W / s_, 0, 1 / s_, -0.5 * H / s_, 0, 0, 1;
  N_inv_ = N_.inverse();

  // Gray levels straight from the frame; gradients from the rectified
  // template (reference point r is its pixel r - 0.5).
  Eigen::Matrix3d to_pixel = Eigen::Matrix3d::Identity();
  to_pixel(0, 2) = to_pixel(1, 2) = -0.5;
  Eigen::VectorXf dx, dy;
  const std::vector<Eigen::Vector2d>& points = full_.points;
  sampleWarped(frame, H_template, points, full_.values);
  sampleWarped(gx, to_pixel, points, dx);
  sampleWarped(gy, to_pixel, points, dy);
  const Eigen::Index m = static_cast<Eigen::Index>(points.size());
  full_.sd.resize(m, 8);
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Vector2d& r = points[static_cast<std::size_t>(k)];
    const double ux = (r.x() - 0.5 * W) / s_, uy = (r.y() - 0.5 * H) / s_;
    // dT/du = s dT/dr.
    const double ax = s_ * static_cast<double>(dx(k)), ay = s_ * static_cast<double>(dy(k));
    const double radial = ax * ux + ay * uy;
    full_.sd.row(k) << static_cast<float>(ax * ux), static_cast<float>(ax * uy), static_cast<float>(ax),
        static_cast<float>(ay * ux), static_cast<float>(ay * uy), static_cast<float>(ay),
        static_cast<float>(-radial * ux), static_cast<float>(-radial * uy);
  }
  if (!(full_.sd.squaredNorm() > 1e-6f))
    throw std::invalid_argument("alignment: the template is textureless (no gradient to align on)");
  full_.precompute();
}

void InverseCompositionalAligner::PointSet::precompute() {
  // What least squares over all the points needs and does not depend on the
  // frame: the steepest-descent block of the normal matrix, SD^T 1, SD^T T.
  const Eigen::MatrixXd s = sd.cast<double>();
  sd_gram = s.transpose() * s;
  sd_sum = s.colwise().sum().transpose();
  sd_t = s.transpose() * values.cast<double>();
  t_sum = static_cast<double>(values.sum());
}

InverseCompositionalAligner::Result InverseCompositionalAligner::align(const cv::Mat& image,
                                                                       const Eigen::Matrix3d& H_start,
                                                                       bool robust) const {
  using Matrix10d = Eigen::Matrix<double, 10, 10>;
  using Vector10d = Eigen::Matrix<double, 10, 1>;
  const Eigen::Index m = static_cast<Eigen::Index>(full_.points.size());
  Result res;
  res.H = H_start;
  Eigen::VectorXf I;
  std::vector<char> inside;
  Eigen::VectorXf w, e;
  std::vector<float> scratch;
  if (robust) {
    w.resize(m);
    e.resize(m);
    scratch.reserve(static_cast<std::size_t>(m));
  }
  // The template's corners in normalised coordinates (the update's size).
  const double hx = N_(0, 2), hy = N_(1, 2);
  const Eigen::Vector2d corner_u[4] = {{hx, hy}, {-hx, hy}, {-hx, -hy}, {hx, -hy}};
  double gain = 1, bias = 0;
  Eigen::Matrix3d H = H_start;
  for (int it = 0; it < options_.max_iterations; ++it) {
    res.inside = sampleWarped(image, H, full_.points, I, &inside);
    if (res.inside < options_.min_inside) break;
    // Normal equations of min sum w (T + [SD, -I, -1] z)^2, z = (dp, a, b).
    Matrix10d M;
    Vector10d g;
    if (!robust) {
      // Least squares: the steepest-descent blocks are precomputed; points
      // outside the frame are taken back out.
      M.topLeftCorner<8, 8>() = full_.sd_gram;
      Eigen::Matrix<double, 8, 1> sd_i = (full_.sd.transpose() * I).cast<double>(), sd_1 = full_.sd_sum,
                                  sd_t = full_.sd_t;
      double ii = static_cast<double>(I.squaredNorm()), i1 = static_cast<double>(I.sum()),
             it_ = static_cast<double>(I.dot(full_.values)), t1 = full_.t_sum, n = static_cast<double>(m);
      if (res.inside < 1.0)
        for (Eigen::Index k = 0; k < m; ++k) {
          if (inside[static_cast<std::size_t>(k)]) continue;
          const Eigen::Matrix<double, 8, 1> sk = full_.sd.row(k).transpose().cast<double>();
          const double ik = static_cast<double>(I(k)), tk = static_cast<double>(full_.values(k));
          M.topLeftCorner<8, 8>() -= sk * sk.transpose();
          sd_i -= sk * ik;
          sd_1 -= sk;
          sd_t -= sk * tk;
          ii -= ik * ik;
          i1 -= ik;
          it_ -= ik * tk;
          t1 -= tk;
          n -= 1;
        }
      M.block<8, 1>(0, 8) = -sd_i;
      M.block<8, 1>(0, 9) = -sd_1;
      M(8, 8) = ii;
      M(8, 9) = i1;
      M(9, 9) = n;
      g << -sd_t, it_, t1;
    } else {
      // Robust weights from the residuals at the current estimate: Huber
      // first, Tukey's biweight once the estimate has settled.
      if (it == 0) {
        // Least-squares gain and bias to start the residuals from.
        double si = 0, st = 0, sii = 0, sit = 0, n = 0;
        for (Eigen::Index k = 0; k < m; ++k) {
          if (!inside[static_cast<std::size_t>(k)]) continue;
          const double a = static_cast<double>(I(k)), b = static_cast<double>(full_.values(k));
          si += a;
          st += b;
          sii += a * a;
          sit += a * b;
          n += 1;
        }
        const double var = sii / n - (si / n) * (si / n);
        gain = var > 1e-9 ? (sit / n - (si / n) * (st / n)) / var : 1.0;
        bias = st / n - gain * si / n;
      }
      scratch.clear();
      for (Eigen::Index k = 0; k < m; ++k) {
        e(k) = full_.values(k) - static_cast<float>(gain) * I(k) - static_cast<float>(bias);
        if (inside[static_cast<std::size_t>(k)]) scratch.push_back(std::abs(e(k)));
      }
      const double sigma =
          std::max(options_.min_scale, kMadToSigma<double> * static_cast<double>(upperMedianInPlace(scratch)));
      const bool tukey = it >= options_.huber_iterations;
      const double c = (tukey ? options_.tukey_c : options_.huber_k) * sigma;
      for (Eigen::Index k = 0; k < m; ++k) {
        const double r = std::abs(static_cast<double>(e(k)));
        double wk = 0;
        if (!inside[static_cast<std::size_t>(k)]) {
          wk = 0;
        } else if (tukey) {
          const double q = r / c;
          wk = q < 1 ? (1 - q * q) * (1 - q * q) : 0.0;
        } else {
          wk = r <= c ? 1.0 : c / r;
        }
        w(k) = static_cast<float>(wk);
      }
      Eigen::Matrix<float, Eigen::Dynamic, 10> A(m, 10);
      A.leftCols<8>() = full_.sd;
      A.col(8) = -I;
      A.col(9).setConstant(-1.0f);
      const Eigen::Matrix<float, Eigen::Dynamic, 10> WA = w.asDiagonal() * A;
      M = (A.transpose() * WA).cast<double>();
      g = -(WA.transpose() * full_.values).cast<double>();
    }
    M.triangularView<Eigen::StrictlyLower>() = M.transpose();
    const Eigen::LDLT<Matrix10d> ldlt(M);
    if (ldlt.info() != Eigen::Success) break;
    const Vector10d z = ldlt.solve(g);
    if (!z.allFinite()) break;
    const Eigen::Matrix<double, 8, 1> dp = z.head<8>();
    gain = z(8);
    bias = z(9);
    const Eigen::Matrix3d Wdp = updateHomography(dp);
    Eigen::Matrix3d next = H * N_inv_ * Wdp.inverse() * N_;
    if (!next.allFinite() || std::abs(next(2, 2)) < 1e-12) break;
    H = next / next(2, 2);
    res.iterations = it + 1;
    double motion = 0;
    for (const Eigen::Vector2d& cu : corner_u) {
      const Eigen::Vector3d q = Wdp * Eigen::Vector3d(cu.x(), cu.y(), 1.0);
      motion = std::max(motion, s_ * (q.head<2>() / q.z() - cu).norm());
    }
    if (motion < options_.min_update_px) {
      res.converged = true;
      break;
    }
  }
  res.H = H;
  res.gain = gain;
  res.bias = bias;
  return res;
}

}  // namespace invjac
