#include "invjac/track/photometric.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "invjac/core/statistics.hpp"

namespace invjac {

namespace {

// Bilinear value of a CV_32F image; false outside [0, W-1] x [0, H-1].
inline bool lookup(const cv::Mat& img, double x, double y, double* v) {
  if (!(x >= 0 && y >= 0 && x <= img.cols - 1 && y <= img.rows - 1)) return false;
  int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  if (x0 >= img.cols - 1) x0 = img.cols - 2;
  if (y0 >= img.rows - 1) y0 = img.rows - 2;
  const double ax = x - x0, ay = y - y0;
  const float* r0 = img.ptr<float>(y0) + x0;
  const float* r1 = img.ptr<float>(y0 + 1) + x0;
  const double a0 = r0[0], a1 = r0[1], b0 = r1[0], b1 = r1[1];
  const double top = a0 + ax * (a1 - a0);
  const double bot = b0 + ax * (b1 - b0);
  *v = top + ay * (bot - top);
  return true;
}

// Image position of reference point (x, y) through the 8 parameters h
// (h33 = 1); false behind the camera.
inline bool project(const double* h, double x, double y, double* u, double* t) {
  const double w = h[6] * x + h[7] * y + 1.0;
  if (!(w > 1e-9)) return false;
  *u = (h[0] * x + h[1] * y + h[2]) / w;
  *t = (h[3] * x + h[4] * y + h[5]) / w;
  return true;
}

// A loss on each residual: the cost is 1/2 sum_k rho(r_k^2), rho'(0) = 1.
struct PointLoss {
  enum Kind { Squares, Tukey };
  Kind kind = Squares;
  double c = 1.0;  // scale, gray levels

  // rho(s) and rho'(s) for s = r^2.
  void evaluate(double s, double* rho, double* drho) const {
    const double c2 = c * c;
    if (kind == Tukey) {
      const double q = s < c2 ? 1.0 - s / c2 : 0.0;  // Tukey's biweight: no pull beyond c
      *rho = c2 / 3.0 * (1.0 - q * q * q);
      *drho = q * q;
    } else {
      *rho = s;
      *drho = 1.0;
    }
  }
};

// Residuals I(H r_k) - a T_k - b; parameters h (8, h33 = 1) and (a, b). A
// robust loss is folded into each residual: it returns sign(r) sqrt(rho(r^2))
// with the Jacobian scaled by rho'(r^2) |r| / sqrt(rho(r^2)), so that Ceres'
// sum of squares is the robust cost with its exact gradient, and the point's
// weight follows its residual at every iteration.
class PhotometricCost : public ceres::CostFunction {
 public:
  PhotometricCost(const cv::Mat& I, const cv::Mat& gx, const cv::Mat& gy, const std::vector<Eigen::Vector2d>& pts,
                  const std::vector<double>& T, const PointLoss& loss, const std::vector<char>& excluded)
      : I_(I), gx_(gx), gy_(gy), pts_(pts), T_(T), loss_(loss), excluded_(excluded) {
    set_num_residuals(static_cast<int>(pts.size()));
    mutable_parameter_block_sizes()->push_back(8);
    mutable_parameter_block_sizes()->push_back(2);
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const double* h = params[0];
    const double a = params[1][0], b = params[1][1];
    for (std::size_t k = 0; k < pts_.size(); ++k) {
      const double x = pts_[k].x(), y = pts_[k].y();
      double v = 0, gx = 0, gy = 0, u = 0, t = 0;
      const bool ok = (excluded_.empty() || !excluded_[k]) && project(h, x, y, &u, &t) && lookup(I_, u, t, &v) &&
                      lookup(gx_, u, t, &gx) && lookup(gy_, u, t, &gy);
      // Points that leave the image, or are excluded, contribute nothing
      // (rather than a step).
      double r = ok ? v - a * T_[k] - b : 0.0, scale = 1.0;
      if (loss_.kind != PointLoss::Squares && ok) {
        double rho = 0, drho = 0;
        loss_.evaluate(r * r, &rho, &drho);
        const double root = std::sqrt(rho);
        if (root > 1e-12) scale = drho * std::abs(r) / root;
        r = std::copysign(root, r);
      }
      residuals[k] = r;
      gx *= scale;
      gy *= scale;
      if (jacobians) {
        if (jacobians[0]) {
          double* J = jacobians[0] + 8 * k;
          if (ok) {
            const double iw = 1.0 / (h[6] * x + h[7] * y + 1.0);
            J[0] = gx * x * iw;
            J[1] = gx * y * iw;
            J[2] = gx * iw;
            J[3] = gy * x * iw;
            J[4] = gy * y * iw;
            J[5] = gy * iw;
            J[6] = -(gx * u + gy * t) * x * iw;
            J[7] = -(gx * u + gy * t) * y * iw;
          } else {
            std::fill(J, J + 8, 0.0);
          }
        }
        if (jacobians[1]) {
          double* J = jacobians[1] + 2 * k;
          J[0] = ok ? -scale * T_[k] : 0.0;
          J[1] = ok ? -scale : 0.0;
        }
      }
    }
    return true;
  }

 private:
  const cv::Mat& I_;
  const cv::Mat& gx_;
  const cv::Mat& gy_;
  const std::vector<Eigen::Vector2d>& pts_;
  const std::vector<double>& T_;
  PointLoss loss_;
  const std::vector<char>& excluded_;
};

// The robust spread sigma (1.4826 MAD, floored at half a gray level so that
// a perfect fit rejects nothing) of the residuals I(H r_k) - a T_k - b over
// the points inside the image, the warp fixed. The gain and bias are
// re-estimated first by weighted least squares alternated with Cauchy
// weights: an occluder skews a plain fit of them, and that would then count
// the template's own darkest and brightest points as outliers. Returns 0 when
// fewer than 16 points are inside. `residuals` gets |r_k|, -1 outside.
double robustSpread(const cv::Mat& I, const double* h, const std::vector<Eigen::Vector2d>& pts,
                    const std::vector<double>& T, double* gb, std::vector<double>* residuals) {
  const std::size_t m = pts.size();
  std::vector<double> iv(m, 0.0), w(m, 0.0), abs_r;
  std::size_t n = 0;
  for (std::size_t k = 0; k < m; ++k) {
    double u = 0, t = 0;
    if (project(h, pts[k].x(), pts[k].y(), &u, &t) && lookup(I, u, t, &iv[k])) {
      w[k] = 1.0;
      ++n;
    }
  }
  if (n < 16) return 0.0;
  double sigma = 0;
  abs_r.reserve(n);
  for (int pass = 0; pass < 6; ++pass) {
    double sw = 0, st = 0, si = 0;
    for (std::size_t k = 0; k < m; ++k) sw += w[k], st += w[k] * T[k], si += w[k] * iv[k];
    const double mt = st / sw, mi = si / sw;
    double stt = 0, sti = 0;
    for (std::size_t k = 0; k < m; ++k) stt += w[k] * (T[k] - mt) * (T[k] - mt), sti += w[k] * (T[k] - mt) * (iv[k] - mi);
    if (stt > 1e-9 * sw) {  // a flat template keeps the gain it had
      gb[0] = sti / stt;
      gb[1] = mi - gb[0] * mt;
    }
    abs_r.clear();
    for (std::size_t k = 0; k < m; ++k)
      if (w[k] > 0) abs_r.push_back(std::abs(iv[k] - gb[0] * T[k] - gb[1]));
    sigma = std::max(kMadToSigma<double> * upperMedianInPlace(abs_r), 0.5);
    const double c = 2.385 * sigma;
    for (std::size_t k = 0; k < m; ++k)
      if (w[k] > 0) {
        const double x = (iv[k] - gb[0] * T[k] - gb[1]) / c;
        w[k] = 1.0 / (1.0 + x * x);
      }
  }
  residuals->assign(m, -1.0);
  for (std::size_t k = 0; k < m; ++k)
    if (w[k] > 0) (*residuals)[k] = std::abs(iv[k] - gb[0] * T[k] - gb[1]);
  return sigma;
}

// Points on a cols x rows grid (raster order) whose 3 x 3 neighbourhood has a
// median |residual| above c (residuals < 0: outside the image, not counted).
std::vector<char> patchOutliers(const std::vector<double>& abs_r, int cols, int rows, double c) {
  std::vector<char> out(abs_r.size(), 0);
  std::vector<double> nb;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) {
      nb.clear();
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int y = j + dj, x = i + di;
          if (x < 0 || y < 0 || x >= cols || y >= rows) continue;
          const double r = abs_r[static_cast<std::size_t>(y * cols + x)];
          if (r >= 0) nb.push_back(r);
        }
      if (nb.empty()) continue;
      out[static_cast<std::size_t>(j * cols + i)] = upperMedianInPlace(nb) > c;
    }
  return out;
}

// Image-pixel mapping of pyramid level with scale s (pixel centres at integers).
Eigen::Matrix3d imageScale(double s) {
  Eigen::Matrix3d A;
  A << s, 0, 0.5 * s - 0.5, 0, s, 0.5 * s - 0.5, 0, 0, 1;
  return A;
}

}  // namespace

PhotometricAligner::PhotometricAligner(const cv::Mat& template_image, const PhotometricOptions& options)
    : options_(options) {
  if (template_image.empty() || template_image.channels() != 1)
    throw std::invalid_argument("photometric alignment: expected a non-empty gray template");
  if (options.pyramid_levels < 1 || options.max_iterations < 1 || options.max_points < 16)
    throw std::invalid_argument("photometric alignment: pyramid_levels, max_iterations >= 1 and max_points >= 16");
  cv::Mat t;
  template_image.convertTo(t, CV_32F);
  for (int l = 0; l < options.pyramid_levels; ++l) {
    if (l > 0) {
      if (t.cols < 16 || t.rows < 16) break;
      cv::pyrDown(t, t);
    }
    Level lv;
    lv.scale = std::ldexp(1.0, -l);
    const double area = static_cast<double>(t.rows) * t.cols;
    const int stride = std::max(1, static_cast<int>(std::ceil(std::sqrt(area / options.max_points))));
    for (int v = 1; v < t.rows - 1; v += stride, ++lv.rows)
      for (int u = 1; u < t.cols - 1; u += stride) {
        lv.points.emplace_back(u + 0.5, v + 0.5);
        lv.values.push_back(t.at<float>(v, u));
      }
    lv.cols = lv.rows > 0 ? static_cast<int>(lv.points.size()) / lv.rows : 0;
    levels_.push_back(std::move(lv));
  }
}

Eigen::Matrix3d PhotometricAligner::align(const cv::Mat& image, const Eigen::Matrix3d& H_in, int* iterations) const {
  if (image.empty() || image.channels() != 1) throw std::invalid_argument("photometric alignment: expected a gray image");
  std::vector<cv::Mat> pyr(levels_.size());
  image.convertTo(pyr[0], CV_32F);
  for (std::size_t l = 1; l < levels_.size(); ++l) cv::pyrDown(pyr[l - 1], pyr[l]);
  Eigen::Matrix3d H = H_in / H_in(2, 2);
  int total = 0;
  for (std::size_t li = levels_.size(); li-- > 0;) {
    const Level& lv = levels_[li];
    const cv::Mat& I = pyr[li];
    if (I.cols < 4 || I.rows < 4) continue;
    cv::Mat gx, gy;
    cv::Sobel(I, gx, CV_32F, 1, 0, 1, 0.5);
    cv::Sobel(I, gy, CV_32F, 0, 1, 1, 0.5);
    const Eigen::Matrix3d A = imageScale(lv.scale);
    const Eigen::Matrix3d B = Eigen::Vector3d(lv.scale, lv.scale, 1.0).asDiagonal();
    Eigen::Matrix3d Hl = A * H * B.inverse();
    Hl /= Hl(2, 2);
    double h[8] = {Hl(0, 0), Hl(0, 1), Hl(0, 2), Hl(1, 0), Hl(1, 1), Hl(1, 2), Hl(2, 0), Hl(2, 1)};
    double gb[2] = {1.0, 0.0};
    // Robust: least squares first (its basin is the widest; a robust loss
    // scaled at a start several pixels off rejects the very edges that would
    // bring it back), then twice Tukey's biweight with patches of outliers
    // left out, each scaled at 4.685 robust sigmas (95 % efficiency on
    // Gaussian residuals) of the residuals where it starts.
    const int rounds = options_.robust ? 3 : 1;
    bool usable = false;
    for (int round = 0; round < rounds; ++round) {
      double h_start[8], gb_start[2];
      std::copy(h, h + 8, h_start);
      std::copy(gb, gb + 2, gb_start);
      PointLoss loss;
      std::vector<char> excluded;
      if (options_.robust && round > 0) {
        std::vector<double> abs_r;
        const double sigma = robustSpread(I, h, lv.points, lv.values, gb, &abs_r);
        if (sigma > 0) {
          loss.kind = PointLoss::Tukey;
          loss.c = 4.685 * sigma;
          excluded = patchOutliers(abs_r, lv.cols, lv.rows, loss.c);
        }
      }
      ceres::Problem::Options popts;
      popts.cost_function_ownership = ceres::TAKE_OWNERSHIP;
      ceres::Problem problem(popts);
      problem.AddResidualBlock(new PhotometricCost(I, gx, gy, lv.points, lv.values, loss, excluded), nullptr, h, gb);
      ceres::Solver::Options sopts;
      sopts.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
      sopts.max_num_iterations = options_.max_iterations;
      sopts.parameter_tolerance = options_.parameter_tolerance;
      sopts.num_threads = 1;
      sopts.logging_type = ceres::SILENT;
      ceres::Solver::Summary summary;
      ceres::Solve(sopts, &problem, &summary);
      total += static_cast<int>(summary.iterations.size());
      if (!summary.IsSolutionUsable()) {  // keep the previous round's result
        std::copy(h_start, h_start + 8, h);
        std::copy(gb_start, gb_start + 2, gb);
        break;
      }
      usable = true;
    }
    if (!usable) continue;
    Eigen::Matrix3d Hn;
    Hn << h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], 1.0;
    if (!Hn.allFinite()) continue;
    H = A.inverse() * Hn * B;
    H /= H(2, 2);
  }
  if (iterations) *iterations = total;
  return H;
}

}  // namespace invjac
