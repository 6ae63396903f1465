#pragma once
// A planar textured target: a gray texture and its metric size.
//
// Target frame (docs/design.md): origin at the centre, X along the texture's
// columns, Y along its rows, Z away from a camera that faces it. The
// texture's outer pixel edges are the target's corners: texture coordinates
// (-0.5, -0.5) and (W-0.5, H-0.5) are the top-left and bottom-right corners.
#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <string>

namespace invjac {

class PlanarTarget {
 public:
  // texture: 8-bit gray (or colour, converted to gray). Throws
  // std::invalid_argument for an empty texture or non-positive / non-finite sizes.
  PlanarTarget(const cv::Mat& texture, double width_m, double height_m);

  // Loads an image file as texture; throws std::runtime_error naming the path.
  static PlanarTarget fromImageFile(const std::string& path, double width_m, double height_m);
  // The project's own texture (see builtinTexture) with the given size.
  static PlanarTarget builtin(double width_m = 1.0, double height_m = 1.0);

  const cv::Mat& texture() const { return texture_; }   // CV_8UC1
  double widthMetres() const { return width_m_; }
  double heightMetres() const { return height_m_; }

  // Target-frame corners (Z = 0), in corner order TL, TR, BR, BL.
  std::array<Eigen::Vector3d, 4> corners() const;
  // Maps texture pixel coordinates (u, v, 1) to target-plane metric (X, Y, 1).
  Eigen::Matrix3d textureToPlane() const;

 private:
  cv::Mat texture_;
  double width_m_, height_m_;
};

// The built-in default texture: generated deterministically, rich at several
// scales (blobs, edges and fine detail) so intensity methods find gradients
// everywhere. `size` is its side in pixels.
cv::Mat builtinTexture(int size = 512);

}  // namespace invjac
