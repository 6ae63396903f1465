#include "invjac/geometry/camera.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace invjac {

void PinholeCamera::validate() const {
  auto positive = [](double v, const char* name) {
    if (!std::isfinite(v) || v <= 0)
      throw std::invalid_argument(std::string("camera: ") + name + " must be a positive finite number, got " +
                                  std::to_string(v));
  };
  positive(fx, "fx");
  positive(fy, "fy");
  if (!std::isfinite(cx) || !std::isfinite(cy)) throw std::invalid_argument("camera: cx and cy must be finite");
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("camera: width and height must be positive, got " + std::to_string(width) + "x" +
                                std::to_string(height));
  if (width > 20000 || height > 20000)
    throw std::invalid_argument("camera: image size " + std::to_string(width) + "x" + std::to_string(height) +
                                " is absurd (limit 20000)");
}

Eigen::Matrix3d PinholeCamera::K() const {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

}  // namespace invjac
