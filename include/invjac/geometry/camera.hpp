#pragma once
// Pinhole camera without distortion. Pixel centres sit at integer
// coordinates (OpenCV's convention): pixel (0, 0) covers [-0.5, 0.5]^2.
#include <Eigen/Core>

namespace invjac {

struct PinholeCamera {
  double fx = 500, fy = 500, cx = 319.5, cy = 239.5;
  int width = 640, height = 480;

  PinholeCamera() = default;
  PinholeCamera(double fx_, double fy_, double cx_, double cy_, int w, int h)
      : fx(fx_), fy(fy_), cx(cx_), cy(cy_), width(w), height(h) {}

  // Throws std::invalid_argument naming the bad field (non-finite or
  // non-positive focal lengths, non-positive image size, non-finite centre).
  void validate() const;

  Eigen::Matrix3d K() const;
  Eigen::Vector2d normalizedToPixel(const Eigen::Vector2d& xn) const { return {fx * xn.x() + cx, fy * xn.y() + cy}; }
  Eigen::Vector2d pixelToNormalized(const Eigen::Vector2d& p) const { return {(p.x() - cx) / fx, (p.y() - cy) / fy}; }
  // Projection of a camera-frame point (Z must be positive to be meaningful).
  Eigen::Vector2d project(const Eigen::Vector3d& Xc) const {
    return normalizedToPixel(Eigen::Vector2d(Xc.x() / Xc.z(), Xc.y() / Xc.z()));
  }
  // True when p lies inside the image, `margin` pixels away from its outer edges.
  bool contains(const Eigen::Vector2d& p, double margin = 0) const {
    return p.x() >= -0.5 + margin && p.y() >= -0.5 + margin && p.x() <= width - 0.5 - margin &&
           p.y() <= height - 0.5 - margin;
  }
};

}  // namespace invjac
