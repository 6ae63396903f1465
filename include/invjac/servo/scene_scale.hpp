#pragma once
// How large the desired view of a scene is: the lengths the learned laws'
// perturbation ranges follow, so that one default suits a postcard at 20 cm
// and a poster at 5 m.
//
// The ranges were measured on the paper's scene (a 1 m target seen from
// 3 m, half-size 1/6 in normalized image units). A scene looks like that
// one, up to scale, when its translations are shrunk by depth / 3 m; a
// target that looks smaller than the paper's (far away, or larger than the
// field of view so that only part of it is seen) also moves further across
// its own image for the same translation, so the scale shrinks with its
// apparent size too. Rotations orbit the target and keep their degrees.
#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/scene/target.hpp"

namespace invjac {

struct SceneScale {
  double depth_m = 3;                // depth of the target plane on the optical axis at the goal
  double target_extent = 1.0 / 6;    // half-size of the target's image, normalized units (geometric mean of both axes)
  double visible_extent = 1.0 / 6;   // same for the part of it inside the image
  double focal_px = 500;             // sqrt(fx fy) of the scenario camera

  // The paper's scene, where the default ranges were measured.
  static constexpr double kReferenceDepth = 3.0;
  static constexpr double kReferenceExtent = 1.0 / 6;

  // Factor on the paper's translation ranges: (depth / 3 m) * min(1, extent / (1/6)),
  // with the target's whole image (points laws, whose detector sees corners
  // outside the image) or only its visible part (intensity laws).
  double translationFactor(bool visible_part) const;
  // Visible half-size in pixels of a camera with focal `focal_px` over the
  // paper's working view (41.7 px): the factor on smoothing and image motions.
  double pixelFactor(double working_focal_px) const;
};

// Throws std::invalid_argument when the target is behind the camera at the goal.
SceneScale sceneScale(const PinholeCamera& camera, const PlanarTarget& target, const Pose& desired_cMo);

}  // namespace invjac
