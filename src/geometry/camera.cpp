#include "invjac/geometry/camera.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace invjac {
namespace {

constexpr double kMinFocalPx = 1e-2, kMaxFocalPx = 1e7;

}  // namespace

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
  // Denormal or astronomic focal lengths overflow every projection (poses
  // come out non-finite); a principal point far off the image is a typo.
  auto focal = [](double v, const char* name) {
    if (v < kMinFocalPx || v > kMaxFocalPx) {
      std::ostringstream os;
      os << "camera: " << name << " = " << v << " px is out of range [" << kMinFocalPx << ", " << kMaxFocalPx << "]";
      throw std::invalid_argument(os.str());
    }
  };
  focal(fx, "fx");
  focal(fy, "fy");
  auto centre = [](double c, int size, const char* name) {
    if (c < -size || c > 2.0 * size) {
      std::ostringstream os;
      os << "camera: " << name << " = " << c << " px lies far outside the image (at most one image size beyond "
         << "its edges, [" << -size << ", " << 2 * size << "])";
      throw std::invalid_argument(os.str());
    }
  };
  centre(cx, width, "cx");
  centre(cy, height, "cy");
}

Eigen::Matrix3d PinholeCamera::K() const {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

}  // namespace invjac
