#include "invjac/track/photometric.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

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

// Residuals I(H r_k) - a T_k - b; parameters h (8, h33 = 1) and (a, b).
class PhotometricCost : public ceres::CostFunction {
 public:
  PhotometricCost(const cv::Mat& I, const cv::Mat& gx, const cv::Mat& gy, const std::vector<Eigen::Vector2d>& pts,
                  const std::vector<double>& T)
      : I_(I), gx_(gx), gy_(gy), pts_(pts), T_(T) {
    set_num_residuals(static_cast<int>(pts.size()));
    mutable_parameter_block_sizes()->push_back(8);
    mutable_parameter_block_sizes()->push_back(2);
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const double* h = params[0];
    const double a = params[1][0], b = params[1][1];
    for (std::size_t k = 0; k < pts_.size(); ++k) {
      const double x = pts_[k].x(), y = pts_[k].y();
      const double w = h[6] * x + h[7] * y + 1.0;
      double v = 0, gx = 0, gy = 0;
      bool ok = w > 1e-9;
      double u = 0, t = 0;
      if (ok) {
        u = (h[0] * x + h[1] * y + h[2]) / w;
        t = (h[3] * x + h[4] * y + h[5]) / w;
        ok = lookup(I_, u, t, &v) && lookup(gx_, u, t, &gx) && lookup(gy_, u, t, &gy);
      }
      // Points that leave the image contribute nothing (rather than a step).
      residuals[k] = ok ? v - a * T_[k] - b : 0.0;
      if (jacobians) {
        if (jacobians[0]) {
          double* J = jacobians[0] + 8 * k;
          if (ok) {
            const double iw = 1.0 / w;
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
          J[0] = ok ? -T_[k] : 0.0;
          J[1] = ok ? -1.0 : 0.0;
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
};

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
    for (int v = 1; v < t.rows - 1; v += stride)
      for (int u = 1; u < t.cols - 1; u += stride) {
        lv.points.emplace_back(u + 0.5, v + 0.5);
        lv.values.push_back(t.at<float>(v, u));
      }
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
    ceres::Problem::Options popts;
    popts.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(popts);
    problem.AddResidualBlock(new PhotometricCost(I, gx, gy, lv.points, lv.values), nullptr, h, gb);
    ceres::Solver::Options sopts;
    sopts.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    sopts.max_num_iterations = options_.max_iterations;
    sopts.parameter_tolerance = options_.parameter_tolerance;
    sopts.num_threads = 1;
    sopts.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(sopts, &problem, &summary);
    total += static_cast<int>(summary.iterations.size());
    if (!summary.IsSolutionUsable()) continue;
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
