#pragma once
// How much of the image the target covers: what tells the servo loop and
// the studies that the target has left the view.
#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/corners.hpp"

namespace invjac {

// Share of the image covered by the quadrilateral of the corners (all in
// front of the camera), in [0, 1].
double imageCoverage(const PinholeCamera& camera, const Corners& corners_px);

}  // namespace invjac
