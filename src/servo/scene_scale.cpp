#include "invjac/servo/scene_scale.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "invjac/servo/interaction.hpp"

namespace invjac {

double SceneScale::translationFactor(bool visible_part) const {
  const double extent = visible_part ? visible_extent : target_extent;
  return depth_m / kReferenceDepth * std::min(1.0, extent / kReferenceExtent);
}

double SceneScale::pixelFactor(double working_focal_px) const {
  // The paper's working view: focal 250 px (half of 500).
  return visible_extent * working_focal_px / (kReferenceExtent * 250.0);
}

SceneScale sceneScale(const PinholeCamera& camera, const PlanarTarget& target, const Pose& cdMo) {
  SceneScale s;
  s.depth_m = planeDepth(cdMo, 0, 0);
  s.focal_px = std::sqrt(camera.fx * camera.fy);
  // Bounding box of the corners in normalized coordinates, and its part
  // inside the image's normalized bounds.
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& X : target.corners()) {
    const Eigen::Vector3d Xc = cdMo * X;
    if (!(Xc.z() > 0)) throw std::invalid_argument("scene scale: the target is behind the camera at the desired pose");
    x0 = std::min(x0, Xc.x() / Xc.z()), x1 = std::max(x1, Xc.x() / Xc.z());
    y0 = std::min(y0, Xc.y() / Xc.z()), y1 = std::max(y1, Xc.y() / Xc.z());
  }
  s.target_extent = 0.5 * std::sqrt((x1 - x0) * (y1 - y0));
  const double ix0 = (-0.5 - camera.cx) / camera.fx, ix1 = (camera.width - 0.5 - camera.cx) / camera.fx;
  const double iy0 = (-0.5 - camera.cy) / camera.fy, iy1 = (camera.height - 0.5 - camera.cy) / camera.fy;
  const double w = std::max(0.0, std::min(x1, ix1) - std::max(x0, ix0));
  const double h = std::max(0.0, std::min(y1, iy1) - std::max(y0, iy0));
  s.visible_extent = 0.5 * std::sqrt(w * h);
  return s;
}

}  // namespace invjac
