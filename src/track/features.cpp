#include "invjac/track/features.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/statistics.hpp"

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

// Bilinear lookup with pixel centres at integers; inside means [0, W-1] x [0, H-1].
template <typename T>
inline bool bilinear(const cv::Mat& img, double x, double y, float* v) {
  if (!(x >= 0 && y >= 0 && x <= img.cols - 1 && y <= img.rows - 1)) return false;
  int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  if (x0 >= img.cols - 1) x0 = img.cols - 2;
  if (y0 >= img.rows - 1) y0 = img.rows - 2;
  const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
  const T* r0 = img.ptr<T>(y0) + x0;
  const T* r1 = img.ptr<T>(y0 + 1) + x0;
  const float top = static_cast<float>(r0[0]) + ax * (static_cast<float>(r0[1]) - static_cast<float>(r0[0]));
  const float bot = static_cast<float>(r1[0]) + ax * (static_cast<float>(r1[1]) - static_cast<float>(r1[0]));
  *v = top + ay * (bot - top);
  return true;
}

template <typename T>
double sampleWarpedT(const cv::Mat& image, const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& points,
                     Eigen::VectorXf& out, std::vector<char>& in) {
  const Eigen::Index m = static_cast<Eigen::Index>(points.size());
  out.resize(m);
  in.resize(static_cast<std::size_t>(m));
  int inside = 0;
  double sum = 0;
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Vector2d& r = points[static_cast<std::size_t>(k)];
    const double w = H(2, 0) * r.x() + H(2, 1) * r.y() + H(2, 2);
    float v = 0;
    bool ok = w > 0;
    if (ok) {
      const double x = (H(0, 0) * r.x() + H(0, 1) * r.y() + H(0, 2)) / w;
      const double y = (H(1, 0) * r.x() + H(1, 1) * r.y() + H(1, 2)) / w;
      ok = bilinear<T>(image, x, y, &v);
    }
    in[static_cast<std::size_t>(k)] = ok;
    if (ok) {
      out(k) = v;
      sum += static_cast<double>(v);
      ++inside;
    }
  }
  if (inside < m) {
    const float fill = inside > 0 ? static_cast<float>(sum / inside) : 128.0f;
    for (Eigen::Index k = 0; k < m; ++k)
      if (!in[static_cast<std::size_t>(k)]) out(k) = fill;
  }
  return m > 0 ? static_cast<double>(inside) / static_cast<double>(m) : 0.0;
}

}  // namespace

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

double robustCorrelation(const Eigen::VectorXf& a, const Eigen::VectorXf& b, double* inlier_share) {
  if (inlier_share) *inlier_share = 0;
  if (a.size() != b.size() || a.size() < 16) return normalizedCorrelation(a, b);
  Eigen::VectorXf na = a, nb = b;
  if (!normalizeFeatures(na) || !normalizeFeatures(nb)) return 0.0;
  const Eigen::ArrayXf r = (na - nb).array().abs();
  std::vector<float> sorted(r.data(), r.data() + r.size());
  const float limit = std::max(0.3f, 3.0f * kMadToSigma<float> * upperMedianInPlace(sorted));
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
  std::vector<float> sorted(r.data(), r.data() + r.size());
  const float limit = std::max(0.3f, 3.0f * kMadToSigma<float> * upperMedianInPlace(sorted));
  int salient = 0, agree = 0;
  // A salient sample agrees when its difference is within the limit or
  // within half its own contrast: on a sharp, mostly flat template matched
  // right, the limit falls to its floor and edge samples differ by more
  // than that from interpolation alone (a disc missed differs by all of it).
  for (Eigen::Index k = 0; k < a.size(); ++k)
    if (std::abs(nb(k)) >= 1.0f) {
      ++salient;
      agree += r(k) <= std::max(limit, 0.5f * std::abs(nb(k)));
    }
  return salient > 0 ? static_cast<double>(agree) / salient : 1.0;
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
