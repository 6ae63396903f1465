#include "invjac/track/alignment.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "sampling.hpp"

#include "invjac/core/statistics.hpp"
#include "invjac/track/features.hpp"
#include "invjac/track/homography.hpp"
#include "invjac/track/learning.hpp"
#include "template_pyramid.hpp"

namespace invjac {

namespace {

// The steepest-descent row of a point at normalised position u whose gray
// level changes by (ax, ay) per normalised unit: d/dp of T(W(p) u) at p = 0.
Eigen::Matrix<float, 1, 8> steepestDescent(double ax, double ay, double ux, double uy) {
  const double radial = ax * ux + ay * uy;
  Eigen::Matrix<float, 1, 8> row;
  row << static_cast<float>(ax * ux), static_cast<float>(ax * uy), static_cast<float>(ax), static_cast<float>(ay * ux),
      static_cast<float>(ay * uy), static_cast<float>(ay), static_cast<float>(-radial * ux),
      static_cast<float>(-radial * uy);
  return row;
}

Eigen::Matrix3d updateHomography(const Eigen::Matrix<double, 8, 1>& p) {
  Eigen::Matrix3d W;
  W << 1 + p(0), p(1), p(2), p(3), 1 + p(4), p(5), p(6), p(7), 1;
  return W;
}

}  // namespace

InverseCompositionalAligner::InverseCompositionalAligner(const cv::Mat& frame, const Eigen::Matrix3d& H_template,
                                                         int width, int height, const AlignmentOptions& options)
    : options_(options) {
  if (width < 8 || height < 8) throw std::invalid_argument("alignment: the template must be at least 8 x 8 pixels");
  if (options.points < 9 || options.max_iterations < 1 || options.candidates < 1 || options.octaves < 1 ||
      options.min_octave_points < 9)
    throw std::invalid_argument("alignment: need at least 9 points, 1 candidate per point, 1 octave and 1 iteration");
  cv::Mat t;
  rectifyTemplate(frame, H_template, width, height).convertTo(t, CV_32F);

  const double W = width, H = height;
  width_ = W;
  height_ = H;
  s_ = 0.5 * std::max(W, H);
  N_ << 1 / s_, 0, -0.5 * W / s_, 0, 1 / s_, -0.5 * H / s_, 0, 0, 1;
  N_inv_ = N_.inverse();
  // Octaves too small to carry a template are left out.
  int halvings = 0;
  while (halvings + 1 < options.octaves && std::min(width, height) >> (halvings + 1) >= 8) ++halvings;
  const FramePyramid pyramid = framePyramid(frame, H_template, W, H, halvings);
  halvings = static_cast<int>(pyramid.images.size());
  for (int o = halvings; o >= 0; --o) {
    Octave octave;
    octave.factor = 1 << o;
    // The template halved o times, as the frame will be.
    const TemplateOctave t_o = templateOctave(t, o, H_template, frame.cols, frame.rows);
    const int count = o == 0 ? options.points : std::max(options.min_octave_points, options.points >> (2 * o));
    PointSet& set = octave.set;
    const std::vector<Eigen::Vector2d> picked = strongestGradientPoints(t_o, count, options.candidates);
    const std::vector<char> kept = insideFrame(H_template, picked, frame.cols, frame.rows, octave.factor);
    for (std::size_t k = 0; k < picked.size(); ++k)
      if (kept[k]) set.points.push_back(picked[k]);
    if (set.points.size() < 9) {
      if (o == 0) throw std::invalid_argument("alignment: fewer than 9 template points inside the frame");
      continue;
    }
    // Gray levels straight from the frame (its octave image): the template
    // resampled once more would be blurred against the frames.
    if (o == 0)
      sampleWarped(frame, H_template, set.points, set.values);
    else
      sampleWarped(pyramid.images[static_cast<std::size_t>(o - 1)],
                   pyramid.to_octave[static_cast<std::size_t>(o - 1)] * H_template, set.points, set.values);
    Eigen::VectorXf dx, dy;
    t_o.gradientAt(set.points, dx, dy);
    const Eigen::Index m = static_cast<Eigen::Index>(set.points.size());
    set.sd.resize(m, 8);
    for (Eigen::Index k = 0; k < m; ++k) {
      const Eigen::Vector2d& r = set.points[static_cast<std::size_t>(k)];
      const double ux = (r.x() - 0.5 * W) / s_, uy = (r.y() - 0.5 * H) / s_;
      // dT/du = s dT/dr.
      set.sd.row(k) = steepestDescent(s_ * static_cast<double>(dx(k)), s_ * static_cast<double>(dy(k)), ux, uy);
    }
    if (!(set.sd.squaredNorm() > 1e-6f)) {
      if (o == 0) throw std::invalid_argument("alignment: the template is textureless (no gradient to align on)");
      continue;
    }
    set.precompute();
    octaves_.push_back(std::move(octave));
  }
}

double InverseCompositionalAligner::weakestConstraint() const {
  const PointSet& set = octaves_.back().set;
  const double m = static_cast<double>(set.points.size());
  const Eigen::VectorXd t = set.values.cast<double>();
  const double t2 = t.squaredNorm(), variance = t2 / m - (set.t_sum / m) * (set.t_sum / m);
  if (!(variance > 1e-6)) return std::numeric_limits<double>::quiet_NaN();  // no texture at all
  // The steepest-descent Gram matrix with gain and bias eliminated (their
  // Schur complement): what a motion costs when the photometry adapts.
  Eigen::Matrix<double, 8, 2> cross;
  cross << set.sd_t, set.sd_sum;
  Eigen::Matrix2d photometric;
  photometric << t2, set.t_sum, set.t_sum, m;
  const Eigen::Matrix<double, 8, 8> S = set.sd_gram - cross * photometric.inverse() * cross.transpose();
  // Corner motion (reference px) per unit of the parameters.
  Eigen::Matrix<double, 8, 8> C;
  const double corners[4][2] = {{0, 0}, {width_, 0}, {width_, height_}, {0, height_}};
  for (int c = 0; c < 4; ++c) {
    const double ux = (corners[c][0] - 0.5 * width_) / s_, uy = (corners[c][1] - 0.5 * height_) / s_;
    C.row(2 * c) = s_ * steepestDescent(1, 0, ux, uy).cast<double>();
    C.row(2 * c + 1) = s_ * steepestDescent(0, 1, ux, uy).cast<double>();
  }
  // min over v of v'Sv / v'C'Cv; a 1 px RMS corner motion has |Cv|^2 = 4.
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix<double, 8, 8>> solver(S, C.transpose() * C,
                                                                                       Eigen::EigenvaluesOnly);
  const double lambda = std::max(0.0, solver.eigenvalues()(0));
  return std::sqrt(4 * lambda / (m * variance));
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

void InverseCompositionalAligner::PointSet::leastSquares(const Eigen::VectorXf& I, const std::vector<char>& inside,
                                                        double inside_share, Matrix10d& M, Vector10d& g) const {
  // The steepest-descent blocks are precomputed; points outside the frame
  // are taken back out.
  const Eigen::Index m = static_cast<Eigen::Index>(points.size());
  M.topLeftCorner<8, 8>() = sd_gram;
  Eigen::Matrix<double, 8, 1> sd_i = (sd.transpose() * I).cast<double>(), sd_1 = sd_sum, sd_tt = sd_t;
  double ii = static_cast<double>(I.squaredNorm()), i1 = static_cast<double>(I.sum()),
         it = static_cast<double>(I.dot(values)), t1 = t_sum, n = static_cast<double>(m);
  if (inside_share < 1.0)
    for (Eigen::Index k = 0; k < m; ++k) {
      if (inside[static_cast<std::size_t>(k)]) continue;
      const Eigen::Matrix<double, 8, 1> sk = sd.row(k).transpose().cast<double>();
      const double ik = static_cast<double>(I(k)), tk = static_cast<double>(values(k));
      M.topLeftCorner<8, 8>() -= sk * sk.transpose();
      sd_i -= sk * ik;
      sd_1 -= sk;
      sd_tt -= sk * tk;
      ii -= ik * ik;
      i1 -= ik;
      it -= ik * tk;
      t1 -= tk;
      n -= 1;
    }
  M.block<8, 1>(0, 8) = -sd_i;
  M.block<8, 1>(0, 9) = -sd_1;
  M(8, 8) = ii;
  M(8, 9) = i1;
  M(9, 9) = n;
  g << -sd_tt, it, t1;
}

void InverseCompositionalAligner::PointSet::robust(const Eigen::VectorXf& I, const std::vector<char>& inside,
                                                  bool tukey, double gain, double bias,
                                                  const AlignmentOptions& options, Eigen::VectorXf& w,
                                                  Eigen::VectorXf& e, std::vector<float>& scratch, Matrix10d& M,
                                                  Vector10d& g) const {
  const Eigen::Index m = static_cast<Eigen::Index>(points.size());
  scratch.clear();
  for (Eigen::Index k = 0; k < m; ++k) {
    e(k) = values(k) - static_cast<float>(gain) * I(k) - static_cast<float>(bias);
    if (inside[static_cast<std::size_t>(k)]) scratch.push_back(std::abs(e(k)));
  }
  std::vector<float> median_scratch;
  const double sigma = std::max(options.min_scale, kMadToSigma<double> * static_cast<double>(
                                                       upperMedianOfNonNegative(scratch, median_scratch)));
  const double c = (tukey ? options.tukey_c : options.huber_k) * sigma;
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
  A.leftCols<8>() = sd;
  A.col(8) = -I;
  A.col(9).setConstant(-1.0f);
  const Eigen::Matrix<float, Eigen::Dynamic, 10> WA = w.asDiagonal() * A;
  M = (A.transpose() * WA).cast<double>();
  g = -(WA.transpose() * values).cast<double>();
}

void InverseCompositionalAligner::PointSet::secondOrder(const Eigen::VectorXf& I, const Eigen::VectorXf& dx,
                                                       const Eigen::VectorXf& dy, const std::vector<char>& inside,
                                                       double gain, double s, const Eigen::Matrix3d& N_inv,
                                                       Matrix10d& M, Vector10d& g) const {
  // Efficient second-order minimisation (Benhimane & Malis, IROS 2004):
  // the mean of the template's steepest descent and the frame's (its
  // gradient mapped onto the template's gray levels by the gain).
  const Eigen::Index m = static_cast<Eigen::Index>(points.size());
  Eigen::Matrix<float, Eigen::Dynamic, 10> A(m, 10);
  Eigen::VectorXf t(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    if (!inside[static_cast<std::size_t>(k)]) {
      A.row(k).setZero();
      t(k) = 0;
      continue;
    }
    const Eigen::Vector2d& r = points[static_cast<std::size_t>(k)];
    const double ux = (r.x() - N_inv(0, 2)) / s, uy = (r.y() - N_inv(1, 2)) / s;
    const Eigen::Matrix<float, 1, 8> frame_sd =
        steepestDescent(s * gain * static_cast<double>(dx(k)), s * gain * static_cast<double>(dy(k)), ux, uy);
    A.block<1, 8>(k, 0) = 0.5f * (sd.row(k) + frame_sd);
    A(k, 8) = -I(k);
    A(k, 9) = -1.0f;
    t(k) = values(k);
  }
  M = (A.transpose() * A).cast<double>();
  g = -(A.transpose() * t).cast<double>();
}

namespace {

// Means, variances and covariance of the samples I and the template values
// T over the points inside the frame: what the best gain and bias and the
// least-squares cost with them are made of.
struct SampleMoments {
  double n = 0, mi = 0, mt = 0, vi = 0, vt = 0, cov = 0;
};

SampleMoments sampleMoments(const Eigen::VectorXf& I, const Eigen::VectorXf& T, const std::vector<char>& inside) {
  double si = 0, st = 0, sii = 0, stt = 0, sit = 0, n = 0;
  const auto add = [&](Eigen::Index k) {
    const double a = static_cast<double>(I(k)), b = static_cast<double>(T(k));
    si += a;
    st += b;
    sii += a * a;
    stt += b * b;
    sit += a * b;
    n += 1;
  };
  // All inside, as on most frames: no test per point (the same sums).
  if (std::memchr(inside.data(), 0, inside.size()) == nullptr)
    for (Eigen::Index k = 0; k < I.size(); ++k) add(k);
  else
    for (Eigen::Index k = 0; k < I.size(); ++k)
      if (inside[static_cast<std::size_t>(k)]) add(k);
  SampleMoments m;
  if (n < 1) return m;
  m.n = n;
  m.mi = si / n;
  m.mt = st / n;
  m.vi = sii / n - m.mi * m.mi;
  m.vt = stt / n - m.mt * m.mt;
  m.cov = sit / n - m.mi * m.mt;
  return m;
}

// Least-squares gain and bias mapping the samples I onto the template
// values T (inside the frame): where robust weights start from.
void leastSquaresGainBias(const Eigen::VectorXf& I, const Eigen::VectorXf& T, const std::vector<char>& inside,
                          double& gain, double& bias) {
  const SampleMoments m = sampleMoments(I, T, inside);
  if (m.n < 1) return;
  gain = m.vi > 1e-9 ? m.cov / m.vi : 1.0;
  bias = m.mt - gain * m.mi;
}

}  // namespace

InverseCompositionalAligner::Result InverseCompositionalAligner::align(const cv::Mat& image,
                                                                       const Eigen::Matrix3d& H_start,
                                                                       bool robust) const {
  Result res;
  Eigen::Matrix3d H = H_start;
  // The frame's octaves, over the template's neighbourhood only.
  // (Robust alignment runs on the full resolution only.)
  const int halvings =
      !robust && octaves_.front().factor > 1 ? static_cast<int>(std::log2(octaves_.front().factor)) : 0;
  const FramePyramid pyramid = framePyramid(image, H, width_, height_, halvings);
  for (const Octave& octave : octaves_) {
    // Robust weights start from where least squares, coarse to fine, has
    // brought the estimate (the tracker runs both): at a coarse octave an
    // occluder's texture is averaged into gray levels that the robust scale
    // no longer tells from the template's (a striped bar over a quarter of
    // the template dragged a robust coarse octave 5 px away).
    if (robust && octave.factor > 1) continue;
    if (octave.factor == 1) {
      res.converged = iterate(octave, image, Eigen::Matrix3d::Identity(), options_.min_update_px, robust, H, res);
      continue;
    }
    const std::size_t i = static_cast<std::size_t>(std::log2(octave.factor)) - 1;
    if (i >= pyramid.images.size()) continue;  // the frame's neighbourhood is too small to halve
    iterate(octave, pyramid.images[i], pyramid.to_octave[i], options_.coarse_update_px * octave.factor, robust, H,
            res);
  }
  res.H = H;
  return res;
}

double InverseCompositionalAligner::PointSet::cost(const Eigen::VectorXf& I, const std::vector<char>& inside) const {
  const SampleMoments m = sampleMoments(I, values, inside);
  if (m.n < 1) return std::numeric_limits<double>::infinity();
  return m.vi > 1e-12 ? m.vt - m.cov * m.cov / m.vi : m.vt;
}

bool InverseCompositionalAligner::iterate(const Octave& octave, const cv::Mat& image, const Eigen::Matrix3d& to_image,
                                          double stop_px, bool robust, Eigen::Matrix3d& H, Result& res) const {
  const PointSet& set = octave.set;
  const Eigen::Index m = static_cast<Eigen::Index>(set.points.size());
  Eigen::VectorXf I, dx, dy;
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
  auto cornerMotion = [&](const Eigen::Matrix3d& Wdp) {
    double motion = 0;
    for (const Eigen::Vector2d& cu : corner_u) {
      const Eigen::Vector3d q = Wdp * Eigen::Vector3d(cu.x(), cu.y(), 1.0);
      motion = std::max(motion, s_ * (q.head<2>() / q.z() - cu).norm());
    }
    return motion;
  };
  double gain = res.gain, bias = res.bias;
  // Least squares must go downhill: the template's gradients predict the
  // frame's only near the optimum, and away from it (or with the frame
  // blurred by motion) a step may raise the cost. Such a step is halved;
  // the last good state is kept when halving does not help.
  double last_cost = std::numeric_limits<double>::infinity(), last_motion = 0, fraction = 1;
  Eigen::Matrix3d last_H = H;
  Eigen::Matrix<double, 8, 1> last_dp = Eigen::Matrix<double, 8, 1>::Zero();
  int halvings = 0;
  for (int it = 0; it < options_.max_iterations; ++it) {
    // Coarse octaves: the frame's own gradients too (ESM), see below.
    const bool esm = !robust && octave.factor > 1;
    if (esm)
      res.inside = sampleWarpedGradient(image, to_image * H, set.points, I, dx, dy, inside);
    else
      res.inside = sampleWarped(image, to_image * H, set.points, I, &inside);
    if (res.inside < options_.min_inside) {
      H = last_H;
      return false;
    }
    if (!robust) {
      const double cost = set.cost(I, inside);
      if (cost > last_cost) {
        H = last_H;
        // A step at the noise level that does not help: the minimum is here.
        if (fraction * last_motion < stop_px) return true;
        if (++halvings > options_.max_halvings) return false;
        fraction *= 0.5;
        H = last_H * N_inv_ * updateHomography(fraction * last_dp).inverse() * N_;
        H /= H(2, 2);
        continue;
      }
      last_cost = cost;
      last_H = H;
      halvings = 0;
      fraction = 1;
    }
    // Normal equations of min sum w (T + [SD, -I, -1] z)^2, z = (dp, a, b).
    Matrix10d M;
    Vector10d g;
    if (esm) {
      set.secondOrder(I, dx, dy, inside, gain, s_, N_inv_, M, g);
    } else if (!robust) {
      set.leastSquares(I, inside, res.inside, M, g);
    } else {
      if (it == 0) leastSquaresGainBias(I, set.values, inside, gain, bias);
      set.robust(I, inside, it >= options_.huber_iterations, gain, bias, options_, w, e, scratch, M, g);
    }
    M.triangularView<Eigen::StrictlyLower>() = M.transpose();
    const Eigen::LDLT<Matrix10d> ldlt(M);
    if (ldlt.info() != Eigen::Success) return false;
    const Vector10d z = ldlt.solve(g);
    if (!z.allFinite()) return false;
    last_dp = z.head<8>();
    const Eigen::Matrix3d Wdp = updateHomography(last_dp);
    Eigen::Matrix3d next = H * N_inv_ * Wdp.inverse() * N_;
    if (!next.allFinite() || std::abs(next(2, 2)) < 1e-12) return false;
    H = next / next(2, 2);
    res.gain = gain = z(8);
    res.bias = bias = z(9);
    ++res.iterations;
    last_motion = cornerMotion(Wdp);
    if (last_motion < stop_px) return true;
  }
  return false;
}

}  // namespace invjac
