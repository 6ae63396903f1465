// The built-in target texture: random Gaussian blobs at six octaves of scale
// (equal contrast per octave, so every coarse-to-fine stage finds gradients)
// plus anti-aliased discs and bars for sharp edges at all orientations.
// Nothing is periodic, so no shift of the texture resembles another.
//
// Generated with invjac::Rng and plain double arithmetic (no OpenCV filters),
// so it is the same image on every machine.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "invjac/core/random.hpp"
#include "invjac/core/angles.hpp"
#include "invjac/scene/target.hpp"

namespace invjac {
namespace {

using Image = std::vector<double>;  // row-major, size x size

// Adds amplitude * exp(-((x-cx)^2 + (y-cy)^2) / (2 sigma^2)) within 3 sigma.
// The Gaussian is separable: two 1-D tables, one product per pixel.
void addBlob(Image& img, int size, double cx, double cy, double sigma, double amplitude) {
  const int r = static_cast<int>(std::ceil(3.0 * sigma));
  const int x0 = std::max(0, static_cast<int>(std::floor(cx)) - r);
  const int x1 = std::min(size - 1, static_cast<int>(std::floor(cx)) + r);
  const int y0 = std::max(0, static_cast<int>(std::floor(cy)) - r);
  const int y1 = std::min(size - 1, static_cast<int>(std::floor(cy)) + r);
  if (x0 > x1 || y0 > y1) return;
  const double k = -0.5 / (sigma * sigma);
  std::vector<double> gx(static_cast<std::size_t>(x1 - x0 + 1));
  for (int x = x0; x <= x1; ++x) gx[static_cast<std::size_t>(x - x0)] = std::exp(k * (x - cx) * (x - cx));
  for (int y = y0; y <= y1; ++y) {
    const double gy = amplitude * std::exp(k * (y - cy) * (y - cy));
    double* row = img.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(size);
    for (int x = x0; x <= x1; ++x) row[x] += gy * gx[static_cast<std::size_t>(x - x0)];
  }
}

// Pixel coverage from a signed distance (negative inside): a 1-pixel ramp.
double coverage(double signed_distance) { return std::clamp(0.5 - signed_distance, 0.0, 1.0); }

// Adds amplitude * coverage of a disc.
void addDisc(Image& img, int size, double cx, double cy, double radius, double amplitude) {
  const int x0 = std::max(0, static_cast<int>(std::floor(cx - radius - 1)));
  const int x1 = std::min(size - 1, static_cast<int>(std::ceil(cx + radius + 1)));
  const int y0 = std::max(0, static_cast<int>(std::floor(cy - radius - 1)));
  const int y1 = std::min(size - 1, static_cast<int>(std::ceil(cy + radius + 1)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double d = std::hypot(x - cx, y - cy) - radius;
      img[static_cast<std::size_t>(y) * static_cast<std::size_t>(size) + static_cast<std::size_t>(x)] +=
          amplitude * coverage(d);
    }
}

// Adds amplitude * coverage of a rectangle of half sizes (a, b) rotated by angle.
void addBox(Image& img, int size, double cx, double cy, double a, double b, double angle, double amplitude) {
  const double c = std::cos(angle), s = std::sin(angle);
  const double reach = std::hypot(a, b) + 1;
  const int x0 = std::max(0, static_cast<int>(std::floor(cx - reach)));
  const int x1 = std::min(size - 1, static_cast<int>(std::ceil(cx + reach)));
  const int y0 = std::max(0, static_cast<int>(std::floor(cy - reach)));
  const int y1 = std::min(size - 1, static_cast<int>(std::ceil(cy + reach)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double u = c * (x - cx) + s * (y - cy), v = -s * (x - cx) + c * (y - cy);
      // Signed distance to the box (exact outside, max-norm inside).
      const double qx = std::abs(u) - a, qy = std::abs(v) - b;
      const double outside = std::hypot(std::max(qx, 0.0), std::max(qy, 0.0));
      const double d = outside + std::min(std::max(qx, qy), 0.0);
      img[static_cast<std::size_t>(y) * static_cast<std::size_t>(size) + static_cast<std::size_t>(x)] +=
          amplitude * coverage(d);
    }
}

}  // namespace

cv::Mat builtinTexture(int size) {
  if (size < 16 || size > 8192)
    throw std::invalid_argument("builtinTexture: size must be in [16, 8192], got " + std::to_string(size));
  Rng rng(0x1A5E7E57ULL);  // fixed: the texture is part of the project
  Image img(static_cast<std::size_t>(size) * static_cast<std::size_t>(size), 0.0);
  const double n = size;

  // Six octaves, sigma = size/8 ... size/256. Blob count ~ area / sigma^2 keeps
  // the variance per octave equal for equal amplitudes; the two coarsest are
  // stronger (wide basins for coarse-to-fine methods) and the finest weaker
  // (less aliasing in distant views, smaller PNG frames).
  for (int octave = 0; octave < 6; ++octave) {
    const double sigma = n / (8.0 * std::pow(2.0, octave));
    const double amplitude = octave < 2 ? 1.4 : (octave == 5 ? 0.6 : 1.0);
    const int count = static_cast<int>(0.5 * (n / sigma) * (n / sigma)) + 4;
    for (int i = 0; i < count; ++i) {
      const double cx = rng.uniform(-2 * sigma, n + 2 * sigma);
      const double cy = rng.uniform(-2 * sigma, n + 2 * sigma);
      addBlob(img, size, cx, cy, sigma * rng.uniform(0.7, 1.4), amplitude * rng.normal());
    }
  }

  // Sharp edges: discs and bars of several sizes and orientations.
  const int shapes = 24 * size / 512 + 8;
  for (int i = 0; i < shapes; ++i) {
    const double cx = rng.uniform(0, n), cy = rng.uniform(0, n);
    const double amplitude = (rng.uniform() < 0.5 ? -1.0 : 1.0) * rng.uniform(2.5, 4.5);
    if (rng.uniform() < 0.4) {
      addDisc(img, size, cx, cy, n * rng.uniform(0.01, 0.06), amplitude);
    } else {
      const double a = n * rng.uniform(0.01, 0.08), b = n * rng.uniform(0.004, 0.03);
      addBox(img, size, cx, cy, a, b, rng.uniform(0, kPi), amplitude);
    }
  }

  // Normalise to mean 128, standard deviation 45, then quantise.
  double mean = 0;
  for (double v : img) mean += v;
  mean /= static_cast<double>(img.size());
  double var = 0;
  for (double v : img) var += (v - mean) * (v - mean);
  const double stddev = std::sqrt(var / static_cast<double>(img.size()));
  const double scale = stddev > 0 ? 45.0 / stddev : 0.0;
  cv::Mat texture(size, size, CV_8UC1);
  for (int y = 0; y < size; ++y) {
    auto* row = texture.ptr<unsigned char>(y);
    for (int x = 0; x < size; ++x) {
      const double v =
          128.0 + scale * (img[static_cast<std::size_t>(y) * static_cast<std::size_t>(size) +
                               static_cast<std::size_t>(x)] -
                           mean);
      row[x] = static_cast<unsigned char>(std::lround(std::clamp(v, 0.0, 255.0)));
    }
  }
  return texture;
}

}  // namespace invjac
