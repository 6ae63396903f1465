#pragma once
// Warp models of the template tracker: how a parameter vector theta moves the
// template in the image, how learning perturbs the reference, and how an
// online prediction corrects the current estimate.
//
// The template lives in *reference coordinates*: the rectangle
// [0, W] x [0, H] (corners TL,TR,BR,BL = rectangleQuad(W, H)), W and H being
// the template size in pixels. A WarpState always carries the homography
// reference -> image; the pose model also keeps the pose it comes from.
//
// Composition (inverse-compositional style, see docs/tracker.md). Learning
// samples the reference image I0 at perturb(ref, dtheta), i.e. it sees what an
// estimate that is off by dtheta sees. Online the frame is sampled at the
// current estimate, the cascade predicts dtheta, and correct() removes that
// offset:
//  - homography: perturb(H0, d) = H0 * W(d), W(d) the homography sending the
//    reference corners c to c + d; correct(H, d) = H * W(d)^-1.
//  - pose: perturb(cMo0, d) = exp(d)^-1 cMo0 (camera moved by twist d, as
//    applyTwist). The offset is removed as a homography of the template,
//    W(d) = H(cMo0)^-1 H(perturb(cMo0, d)): correct(cMo, d) is the pose
//    nearest to H(cMo) W(d)^-1 (exact for the image at any pose, which a
//    rigid offset carried in the target frame is not). The nearest pose is
//    still an approximation far from the reference tilt: the 6 twists learned
//    there do not span the offsets another tilt produces (docs/tracker.md).
#include <Eigen/Core>
#include <memory>
#include <string>

#include "invjac/core/random.hpp"
#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/track/homography.hpp"

namespace invjac {

enum class WarpType { Homography, Pose };

std::string toString(WarpType type);         // "homography" / "pose"
WarpType warpTypeFromString(const std::string& name);  // throws std::invalid_argument

struct WarpState {
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();  // reference -> image
  Pose cMo;                                         // pose model only
};

class WarpModel {
 public:
  virtual ~WarpModel() = default;
  virtual WarpType type() const = 0;
  virtual int dimension() const = 0;

  // The state whose reference corners project to `corners` in the image.
  virtual WarpState fromCorners(const Corners& corners) const = 0;
  virtual WarpState perturb(const WarpState& reference, const Eigen::VectorXd& dtheta) const = 0;
  virtual WarpState correct(const WarpState& current, const WarpState& reference,
                            const Eigen::VectorXd& dtheta) const = 0;
  // One learning perturbation for a cascade level whose corner displacements
  // reach about `fraction` of the template size.
  virtual Eigen::VectorXd drawPerturbation(const WarpState& reference, double fraction, Rng& rng) const = 0;
  // Parameter change -> approximate RMS corner motion in pixels (early exit).
  virtual double cornerMotion(const WarpState& reference, const Eigen::VectorXd& dtheta) const = 0;
  // Constant-velocity prediction: the state that moves on from `current` as
  // `current` moved on from `previous`. Throws std::invalid_argument when no
  // state fits the prediction.
  virtual WarpState extrapolate(const WarpState& current, const WarpState& previous) const = 0;
  // The state nearest to homography H (reference -> image), e.g. after an
  // alignment on the homography: H itself, or for the pose warp the nearest
  // pose (`near` when H is degenerate).
  virtual WarpState fromHomography(const Eigen::Matrix3d& H, const WarpState& near) const = 0;

  double width() const { return width_; }
  double height() const { return height_; }
  Corners referenceCorners() const { return rectangleQuad(width_, height_); }
  Corners imageCorners(const WarpState& s) const { return applyHomography(s.H, referenceCorners()); }

 protected:
  WarpModel(double width, double height);
  double width_, height_;
};

// 8-DOF: theta = displacements of the 4 reference corners (pixels).
class HomographyWarp : public WarpModel {
 public:
  HomographyWarp(double width, double height) : WarpModel(width, height) {}
  WarpType type() const override { return WarpType::Homography; }
  int dimension() const override { return 8; }
  WarpState fromCorners(const Corners& corners) const override;
  WarpState perturb(const WarpState& reference, const Eigen::VectorXd& dtheta) const override;
  WarpState correct(const WarpState& current, const WarpState& reference, const Eigen::VectorXd& dtheta) const override;
  // Each corner coordinate uniform in +-fraction of the template width / height.
  Eigen::VectorXd drawPerturbation(const WarpState& reference, double fraction, Rng& rng) const override;
  double cornerMotion(const WarpState& reference, const Eigen::VectorXd& dtheta) const override;
  // Each image corner moves on by its last displacement.
  WarpState extrapolate(const WarpState& current, const WarpState& previous) const override;
  WarpState fromHomography(const Eigen::Matrix3d& H, const WarpState& near) const override;

  // W(d): reference corners c -> c + d.
  Eigen::Matrix3d displacementHomography(const Eigen::VectorXd& d) const;
};

// 6-DOF: theta = camera twist (v, w) in the reference camera frame. Needs a
// calibrated camera and the target's metric size (reference rectangle maps
// onto the target, centred, X right, Y down).
class PoseWarp : public WarpModel {
 public:
  PoseWarp(double width, double height, const PinholeCamera& camera, double width_m, double height_m);
  WarpType type() const override { return WarpType::Pose; }
  int dimension() const override { return 6; }
  // Pose from the 4 corners by planar PnP (OpenCV IPPE); throws
  // std::invalid_argument when no pose puts the target in front of the camera.
  WarpState fromCorners(const Corners& corners) const override;
  WarpState fromPose(const Pose& cMo) const;
  WarpState perturb(const WarpState& reference, const Eigen::VectorXd& dtheta) const override;
  WarpState correct(const WarpState& current, const WarpState& reference, const Eigen::VectorXd& dtheta) const override;
  // A motion of the camera about the target's centre (so rotations do not
  // sweep the target across the image), returned as the equivalent camera
  // twist: shifts up to fraction * W across and fraction * Z in depth, tilts
  // up to fraction / 2 rad and roll up to fraction rad.
  Eigen::VectorXd drawPerturbation(const WarpState& reference, double fraction, Rng& rng) const override;
  double cornerMotion(const WarpState& reference, const Eigen::VectorXd& dtheta) const override;
  // The camera repeats its last motion: cMo (cMo_prev)^-1 cMo.
  WarpState extrapolate(const WarpState& current, const WarpState& previous) const override;
  WarpState fromHomography(const Eigen::Matrix3d& H, const WarpState& near) const override;

  const PinholeCamera& camera() const { return camera_; }
  double widthMetres() const { return width_m_; }
  double heightMetres() const { return height_m_; }
  // The pose whose homography is nearest to H (scale from the first two
  // columns, then the nearest rotation); `fallback` when H is degenerate.
  Pose poseFromHomography(const Eigen::Matrix3d& H, const Pose& fallback) const;

 private:
  PinholeCamera camera_;
  double width_m_, height_m_;
  Eigen::Matrix3d ref_to_plane_;  // reference (u, v, 1) -> target plane (X, Y, 1)
};

}  // namespace invjac
