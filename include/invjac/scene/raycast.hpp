#pragma once
// A second renderer, written apart from ViewRenderer so that sequences it
// makes test the trackers on images they were not tuned on.
//
// Where ViewRenderer maps image points through a homography and filters the
// texture with mip-maps, the ray caster shoots rays: for every pixel an n x n
// stratified set of sub-pixel rays (a box filter over the pixel), each
// intersected with every plane of the scene (nearest hit wins, so occluding
// cards are real geometry in front of the target), the texture read by
// Catmull-Rom bicubic interpolation and shaded by a point light (Lambert,
// inverse-square falloff). Motion blur is temporal: each sub-pixel ray also
// carries its own instant within the exposure, at which the planes' poses
// are taken (distribution ray tracing), instead of blurring the image.
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"

namespace invjac {

// A textured rectangle: texture (CV_32FC1, gray levels 0..255) spread over
// width_m x height_m, centred on its frame's origin in its Z = 0 plane, X
// along the texture's columns (the target convention of docs/design.md).
struct RaycastPlane {
  cv::Mat texture;
  double width_m = 1, height_m = 1;
  bool shaded = true;  // lit by the point light (false: emits its texture as is)
};

// Where every plane is at one instant of the exposure.
using PlanePoses = std::vector<Pose>;

struct RaycastLight {
  Eigen::Vector3d position_c{0, 0, 0};  // point light, camera frame (metres)
  double ambient = 0.35;                // share of the shading that does not depend on the light
  double reference_distance_m = 2.0;    // distance at which the diffuse term is 1 for normal incidence
};

struct RaycastOptions {
  int supersampling = 4;    // n: n x n rays per pixel (stratified, jittered from `seed`)
  int time_samples = 1;     // exposure instants per pixel (1: no motion blur)
  std::uint64_t seed = 1;   // jitter of the sub-pixel positions and instants
  float background = 110.0f;  // what a ray that hits no plane sees
};

// `poses_at(s)` gives every plane's cMo at the exposure instant s in [0, 1]
// (called time_samples times per frame, s at the centres of equal slices);
// the planes are tested in order, the nearest hit in front of the camera wins.
// Returns CV_32FC1, unclamped gray levels.
cv::Mat raycastView(const PinholeCamera& camera, const std::vector<RaycastPlane>& planes,
                    const std::function<PlanePoses(double)>& poses_at, const RaycastLight& light,
                    const RaycastOptions& options);

// Catmull-Rom bicubic sample of a CV_32FC1 image at (x, y), pixel centres at
// integers, edges clamped.
float sampleBicubic(const cv::Mat& image, double x, double y);

}  // namespace invjac
