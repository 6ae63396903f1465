#include "invjac/scene/target.hpp"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "invjac/io/image_file.hpp"

namespace invjac {

PlanarTarget::PlanarTarget(const cv::Mat& texture, double width_m, double height_m)
    : width_m_(width_m), height_m_(height_m) {
  if (texture.empty()) throw std::invalid_argument("target: texture is empty");
  // A few pixels cannot texture a target (nothing to track or servo on).
  if (texture.cols < 8 || texture.rows < 8)
    throw std::invalid_argument("target: texture is " + std::to_string(texture.cols) + "x" +
                                std::to_string(texture.rows) + " pixels, at least 8x8 needed");
  if (!std::isfinite(width_m) || width_m <= 0)
    throw std::invalid_argument("target: width_m must be a positive finite number, got " + std::to_string(width_m));
  if (!std::isfinite(height_m) || height_m <= 0)
    throw std::invalid_argument("target: height_m must be a positive finite number, got " +
                                std::to_string(height_m));
  if (texture.depth() != CV_8U)
    throw std::invalid_argument("target: texture must be an 8-bit image (gray, BGR or BGRA)");
  switch (texture.channels()) {
    case 1: texture_ = texture.clone(); break;
    case 3: cv::cvtColor(texture, texture_, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(texture, texture_, cv::COLOR_BGRA2GRAY); break;
    default:
      throw std::invalid_argument("target: texture has " + std::to_string(texture.channels()) +
                                  " channels, expected 1, 3 or 4");
  }
}

PlanarTarget PlanarTarget::fromImageFile(const std::string& path, double width_m, double height_m) {
  cv::Mat image;
  try {
    image = readImageFile(path, cv::IMREAD_GRAYSCALE);
  } catch (const std::exception& e) {
    throw std::runtime_error("target: cannot read texture image '" + path + "': " + e.what());
  }
  if (image.empty()) throw std::runtime_error("target: cannot read texture image '" + path + "'");
  return PlanarTarget(image, width_m, height_m);
}

PlanarTarget PlanarTarget::builtin(double width_m, double height_m) {
  // Generating the texture takes a while; every builtin target shares one copy.
  static const cv::Mat texture = builtinTexture();
  return PlanarTarget(texture, width_m, height_m);
}

std::array<Eigen::Vector3d, 4> PlanarTarget::corners() const {
  const double hw = 0.5 * width_m_, hh = 0.5 * height_m_;
  return {Eigen::Vector3d(-hw, -hh, 0), Eigen::Vector3d(hw, -hh, 0), Eigen::Vector3d(hw, hh, 0),
          Eigen::Vector3d(-hw, hh, 0)};
}

Eigen::Matrix3d PlanarTarget::textureToPlane() const {
  // Texel edges -0.5 and W-0.5 map to -width/2 and +width/2.
  const double sx = width_m_ / texture_.cols, sy = height_m_ / texture_.rows;
  Eigen::Matrix3d T;
  T << sx, 0, sx * 0.5 - 0.5 * width_m_,  //
      0, sy, sy * 0.5 - 0.5 * height_m_,  //
      0, 0, 1;
  return T;
}

}  // namespace invjac
