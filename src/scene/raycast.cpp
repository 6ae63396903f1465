#include "invjac/scene/raycast.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "invjac/core/interrupt.hpp"

namespace invjac {
// Named, so that a unity build does not merge these helpers with other files' anonymous ones.
namespace raycast_detail {
namespace {

// A hash of (seed, a, b) to [0, 1): the jitter of one sub-pixel ray. A hash
// rather than a random stream keeps every pixel independent of the others.
double hashUnit(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = seed ^ (a * 0x9E3779B97F4A7C15ull) ^ (b * 0xC2B2AE3D27D4EB4Full);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
}

// Catmull-Rom weights for the four taps around a fractional position t in [0, 1).
void catmullRom(double t, double w[4]) {
  const double t2 = t * t, t3 = t2 * t;
  w[0] = 0.5 * (-t3 + 2 * t2 - t);
  w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5 * (t3 - t2);
}

// One plane at one instant, ready for intersection.
struct PlacedPlane {
  Eigen::Matrix3d Rt;     // target <- camera rotation
  Eigen::Vector3d t, n;   // origin and normal in the camera frame
};

struct Hit {
  int plane = -1;
  double u = 0, v = 0;  // texture pixel coordinates
  Eigen::Vector3d point_c, normal_c;
};

Hit intersect(const Eigen::Vector3d& dir, const std::vector<RaycastPlane>& planes,
              const std::vector<PlacedPlane>& placed) {
  Hit best;
  double best_depth = std::numeric_limits<double>::infinity();
  for (std::size_t p = 0; p < planes.size(); ++p) {
    const PlacedPlane& pp = placed[p];
    const double denom = pp.n.dot(dir);
    if (std::abs(denom) < 1e-12) continue;  // ray parallel to the plane
    const double lambda = pp.n.dot(pp.t) / denom;
    if (lambda <= 0 || lambda >= best_depth) continue;
    const Eigen::Vector3d x = lambda * dir;
    const Eigen::Vector3d xo = pp.Rt * (x - pp.t);
    const RaycastPlane& pl = planes[p];
    const double hw = 0.5 * pl.width_m, hh = 0.5 * pl.height_m;
    if (xo.x() < -hw || xo.x() > hw || xo.y() < -hh || xo.y() > hh) continue;
    best_depth = lambda;
    best.plane = static_cast<int>(p);
    // Texture edges -0.5 and W - 0.5 are the plane's edges -w/2 and +w/2.
    best.u = (xo.x() / pl.width_m + 0.5) * pl.texture.cols - 0.5;
    best.v = (xo.y() / pl.height_m + 0.5) * pl.texture.rows - 0.5;
    best.point_c = x;
    best.normal_c = pp.n;
  }
  return best;
}

double shading(const RaycastLight& light, const Hit& hit) {
  const Eigen::Vector3d to_light = light.position_c - hit.point_c;
  const double d = to_light.norm();
  if (d < 1e-9) return 1.0;
  const double cosine = std::abs(hit.normal_c.dot(to_light)) / d;  // both sides lit alike
  const double falloff = (light.reference_distance_m * light.reference_distance_m) / (d * d);
  return light.ambient + (1.0 - light.ambient) * cosine * falloff;
}

float bicubic(const cv::Mat& image, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  double wx[4], wy[4];
  catmullRom(x - x0, wx);
  catmullRom(y - y0, wy);
  double sum = 0;
  for (int j = 0; j < 4; ++j) {
    const int yy = std::clamp(y0 - 1 + j, 0, image.rows - 1);
    const float* row = image.ptr<float>(yy);
    double r = 0;
    for (int i = 0; i < 4; ++i) r += wx[i] * static_cast<double>(row[std::clamp(x0 - 1 + i, 0, image.cols - 1)]);
    sum += wy[j] * r;
  }
  return static_cast<float>(sum);
}

cv::Mat render(const PinholeCamera& camera, const std::vector<RaycastPlane>& planes,
               const std::function<PlanePoses(double)>& poses_at, const RaycastLight& light, const RaycastOptions& o) {
  camera.validate();
  if (o.supersampling < 1 || o.supersampling > 16) throw std::invalid_argument("raycast: supersampling must be in [1, 16]");
  if (o.time_samples < 1 || o.time_samples > 64) throw std::invalid_argument("raycast: time samples must be in [1, 64]");
  for (const RaycastPlane& p : planes)
    if (p.texture.type() != CV_32FC1 || p.texture.empty())
      throw std::invalid_argument("raycast: plane textures must be non-empty CV_32FC1");

  // Every plane placed at each exposure instant.
  std::vector<std::vector<PlacedPlane>> at(static_cast<std::size_t>(o.time_samples));
  for (int k = 0; k < o.time_samples; ++k) {
    const PlanePoses poses = poses_at((k + 0.5) / o.time_samples);
    if (poses.size() != planes.size()) throw std::invalid_argument("raycast: one pose per plane expected");
    for (const Pose& cMo : poses)
      at[static_cast<std::size_t>(k)].push_back({cMo.rotation().transpose(), cMo.translation(), cMo.rotation().col(2)});
  }

  const int n = o.supersampling, rays = n * n;
  cv::Mat out(camera.height, camera.width, CV_32FC1);
  for (int y = 0; y < camera.height; ++y) {
    // A frame of many rays per pixel takes seconds: Ctrl-C stops it within a row.
    if (interrupted()) throw Interrupted("interrupted while ray casting");
    float* row = out.ptr<float>(y);
    for (int x = 0; x < camera.width; ++x) {
      const auto pixel = static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(camera.width) +
                         static_cast<std::uint64_t>(x);
      // The instants are spread over the rays of the pixel (stratified), from a
      // per-pixel offset so neighbouring pixels do not share a pattern.
      const auto time_offset = static_cast<int>(hashUnit(o.seed, pixel, 1u << 30) * o.time_samples);
      double sum = 0;
      for (int s = 0; s < rays; ++s) {
        const double jx = hashUnit(o.seed, pixel, 2 * static_cast<std::uint64_t>(s));
        const double jy = hashUnit(o.seed, pixel, 2 * static_cast<std::uint64_t>(s) + 1);
        // Pixel (x, y) covers [x - 0.5, x + 0.5] x [y - 0.5, y + 0.5].
        const double px = x - 0.5 + ((s % n) + jx) / n;
        const double py = y - 0.5 + ((s / n) + jy) / n;
        const Eigen::Vector3d dir((px - camera.cx) / camera.fx, (py - camera.cy) / camera.fy, 1.0);
        const auto& placed = at[static_cast<std::size_t>((s + time_offset) % o.time_samples)];
        const Hit hit = intersect(dir, planes, placed);
        if (hit.plane < 0) {
          sum += static_cast<double>(o.background);
          continue;
        }
        const RaycastPlane& pl = planes[static_cast<std::size_t>(hit.plane)];
        const double albedo = bicubic(pl.texture, hit.u, hit.v);
        sum += pl.shaded ? albedo * shading(light, hit) : albedo;
      }
      row[x] = static_cast<float>(sum / rays);
    }
  }
  return out;
}

}  // namespace
}  // namespace raycast_detail


float sampleBicubic(const cv::Mat& image, double x, double y) { return raycast_detail::bicubic(image, x, y); }

cv::Mat raycastView(const PinholeCamera& camera, const std::vector<RaycastPlane>& planes,
                    const std::function<PlanePoses(double)>& poses_at, const RaycastLight& light,
                    const RaycastOptions& options) {
  return raycast_detail::render(camera, planes, poses_at, light, options);
}

}  // namespace invjac
