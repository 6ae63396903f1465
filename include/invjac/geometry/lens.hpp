#pragma once
// A calibrated camera: a pinhole camera and the distortion of its lens.
//
// Two lens models, each as its calibration tool defines it:
//  - Brown-Conrady as OpenCV (and ROS's plumb_bob / rational_polynomial)
//    writes it: k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4]]], from ideal
//    normalised coordinates to distorted ones. The way back has no closed
//    form and is solved numerically.
//  - ViSP's perspectiveProjWithDistortion: two separate coefficients, kud
//    from undistorted to distorted pixels (u = u0 + px x (1 + kud r^2), r the
//    ideal normalised radius) and kdu from distorted to undistorted ones
//    (x = (u - u0) / px (1 + kdu rd^2), rd the distorted one). They are
//    fitted apart and are not exact inverses of each other; each direction
//    uses its own, as ViSP does (vpMeterPixelConversion, vpPixelMeterConversion,
//    and vpImageTools::undistort for whole images, which uses kud).
//
// "Ideal" pixels are those of the pinhole camera (the undistorted image),
// "observed" pixels those of the image as the lens took it; both with pixel
// centres at integers.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/corners.hpp"

namespace invjac {

struct LensDistortion {
  enum class Model { None, Brown, Visp };
  Model model = Model::None;
  std::vector<double> brown;  // OpenCV's order; 4, 5, 8 or 12 coefficients
  double kud = 0, kdu = 0;    // ViSP's

  static LensDistortion none() { return {}; }
  static LensDistortion opencv(std::vector<double> coefficients);
  static LensDistortion visp(double kud, double kdu);

  // True when the lens changes no pixel (no model, or all coefficients 0).
  bool isIdentity() const;
  // Throws std::invalid_argument for a coefficient count the model does not
  // have or a non-finite coefficient.
  void validate() const;
  std::string describe() const;  // e.g. "OpenCV k1..k3,p1,p2 (5 coefficients)"
};

struct CalibratedCamera {
  PinholeCamera pinhole;  // the intrinsics of the ideal (undistorted) image
  LensDistortion lens;

  CalibratedCamera() = default;
  CalibratedCamera(const PinholeCamera& camera, LensDistortion distortion = {})
      : pinhole(camera), lens(std::move(distortion)) {}

  bool distorted() const { return !lens.isIdentity(); }
  // Ideal pixel -> observed pixel.
  Eigen::Vector2d distort(const Eigen::Vector2d& ideal) const;
  // Observed pixel -> ideal pixel; nullopt where the Brown model cannot be
  // inverted (far outside the calibrated field, where it folds).
  std::optional<Eigen::Vector2d> undistort(const Eigen::Vector2d& observed) const;
  // Corner by corner; non-finite corners stay non-finite, a corner that
  // cannot be undistorted becomes NaN.
  Corners distort(const Corners& ideal) const;
  Corners undistort(const Corners& observed) const;
  // A camera-frame point to observed pixels.
  Eigen::Vector2d project(const Eigen::Vector3d& Xc) const { return distort(pinhole.project(Xc)); }

  void validate() const;  // the pinhole camera's and the lens' checks
};

// Turns the frames of a calibrated camera into those its pinhole camera would
// take (same size and intrinsics; what the lens did not see is black). The
// remap table is computed once, for the camera's image size.
class FrameUndistorter {
 public:
  explicit FrameUndistorter(const CalibratedCamera& camera);
  // Any depth and channel count; throws std::invalid_argument for a frame of
  // another size than the camera's.
  cv::Mat operator()(const cv::Mat& frame) const;

 private:
  cv::Size size_;
  cv::Mat map1_, map2_;
};

}  // namespace invjac
