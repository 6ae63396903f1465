#include "invjac/track/warp.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <stdexcept>
#include <vector>

namespace invjac {

std::string toString(WarpType type) { return type == WarpType::Pose ? "pose" : "homography"; }

WarpType warpTypeFromString(const std::string& name) {
  if (name == "homography") return WarpType::Homography;
  if (name == "pose") return WarpType::Pose;
  throw std::invalid_argument("unknown warp \"" + name + "\" (expected homography or pose)");
}

WarpModel::WarpModel(double width, double height) : width_(width), height_(height) {
  if (!(width >= 2 && height >= 2 && std::isfinite(width) && std::isfinite(height)))
    throw std::invalid_argument("warp: template size must be at least 2 x 2 pixels");
}

// ---- homography -------------------------------------------------------------

Eigen::Matrix3d HomographyWarp::displacementHomography(const Eigen::VectorXd& d) const {
  if (d.size() != 8) throw std::invalid_argument("homography warp: expected 8 parameters");
  const Corners ref = referenceCorners();
  Corners moved = ref;
  for (std::size_t i = 0; i < 4; ++i) moved[i] += d.segment<2>(static_cast<Eigen::Index>(2 * i));
  return homographyFromQuads(ref, moved);
}

WarpState HomographyWarp::fromCorners(const Corners& corners) const {
  WarpState s;
  s.H = homographyFromQuads(referenceCorners(), corners);
  return s;
}

WarpState HomographyWarp::extrapolate(const WarpState& current, const WarpState& previous) const {
  const Corners c = imageCorners(current), p = imageCorners(previous);
  Corners next;
  for (std::size_t i = 0; i < 4; ++i) next[i] = 2.0 * c[i] - p[i];
  return fromCorners(next);
}

WarpState HomographyWarp::fromHomography(const Eigen::Matrix3d& H, const WarpState& near) const {
  WarpState s = near;
  s.H = H / H(2, 2);
  return s;
}

WarpState HomographyWarp::perturb(const WarpState& reference, const Eigen::VectorXd& dtheta) const {
  WarpState s = reference;
  s.H = reference.H * displacementHomography(dtheta);
  return s;
}

WarpState HomographyWarp::correct(const WarpState& current, const WarpState&, const Eigen::VectorXd& dtheta) const {
  WarpState s = current;
  s.H = current.H * displacementHomography(dtheta).inverse();
  s.H /= s.H(2, 2);
  return s;
}

Eigen::VectorXd HomographyWarp::drawPerturbation(const WarpState&, double fraction, Rng& rng) const {
  Eigen::VectorXd d(8);
  for (int i = 0; i < 4; ++i) {
    d(2 * i) = rng.uniform(-fraction * width_, fraction * width_);
    d(2 * i + 1) = rng.uniform(-fraction * height_, fraction * height_);
  }
  return d;
}

double HomographyWarp::cornerMotion(const WarpState&, const Eigen::VectorXd& dtheta) const {
  return dtheta.norm() / 2.0;  // RMS over 4 corners of the 2-vectors
}

// ---- pose -------------------------------------------------------------------

PoseWarp::PoseWarp(double width, double height, const PinholeCamera& camera, double width_m, double height_m)
    : WarpModel(width, height), camera_(camera), width_m_(width_m), height_m_(height_m) {
  camera_.validate();
  if (!(width_m > 0 && height_m > 0 && std::isfinite(width_m) && std::isfinite(height_m)))
    throw std::invalid_argument("pose warp: target size must be positive (metres)");
  ref_to_plane_ << width_m / width, 0, -0.5 * width_m, 0, height_m / height, -0.5 * height_m, 0, 0, 1;
}

WarpState PoseWarp::fromPose(const Pose& cMo) const {
  WarpState s;
  s.cMo = cMo;
  Eigen::Matrix3d Rt;
  Rt.col(0) = cMo.rotation().col(0);
  Rt.col(1) = cMo.rotation().col(1);
  Rt.col(2) = cMo.translation();
  s.H = camera_.K() * Rt * ref_to_plane_;
  s.H /= s.H(2, 2);
  return s;
}

WarpState PoseWarp::fromCorners(const Corners& corners) const {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  const Corners ref = referenceCorners();
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector3d X = ref_to_plane_ * Eigen::Vector3d(ref[i].x(), ref[i].y(), 1.0);
    object.emplace_back(X.x(), X.y(), 0.0);
    image.emplace_back(corners[i].x(), corners[i].y());
  }
  const Eigen::Matrix3d K = camera_.K();
  const cv::Matx33d Kcv(K(0, 0), K(0, 1), K(0, 2), K(1, 0), K(1, 1), K(1, 2), K(2, 0), K(2, 1), K(2, 2));
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(object, image, Kcv, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE))
    throw std::invalid_argument("pose warp: no pose fits the initial corners");
  const Eigen::Vector3d r(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  if (!(t.z() > 0)) throw std::invalid_argument("pose warp: the initial corners put the target behind the camera");
  return fromPose(Pose::fromThetaU(t, r));
}

WarpState PoseWarp::extrapolate(const WarpState& current, const WarpState& previous) const {
  return fromPose(current.cMo * previous.cMo.inverse() * current.cMo);
}

WarpState PoseWarp::fromHomography(const Eigen::Matrix3d& H, const WarpState& near) const {
  return fromPose(poseFromHomography(H, near.cMo));
}

WarpState PoseWarp::perturb(const WarpState& reference, const Eigen::VectorXd& dtheta) const {
  if (dtheta.size() != 6) throw std::invalid_argument("pose warp: expected 6 parameters");
  return fromPose(applyTwist(reference.cMo, Vector6d(dtheta)));
}

WarpState PoseWarp::correct(const WarpState& current, const WarpState& reference, const Eigen::VectorXd& dtheta) const {
  if (dtheta.size() != 6) throw std::invalid_argument("pose warp: expected 6 parameters");
  // The offset learning saw, in the template's own coordinates: W(d) =
  // H(cMo0)^-1 H(perturb(cMo0, d)). Removing it from the current homography
  // is exact for the image whatever the current pose (a rigid offset carried
  // in the target frame is not: a tilt looks different from another tilt);
  // the result is then read back as the nearest pose.
  const Eigen::Matrix3d W = reference.H.inverse() * perturb(reference, dtheta).H;
  return fromPose(poseFromHomography(current.H * W.inverse(), current.cMo));
}

Pose PoseWarp::poseFromHomography(const Eigen::Matrix3d& H, const Pose& fallback) const {
  // H ~ K [r1 r2 t] ref_to_plane: scale the first two columns to unit
  // length (on average), then take the nearest rotation (polar decomposition).
  const Eigen::Matrix3d M = camera_.K().inverse() * H * ref_to_plane_.inverse();
  double lambda = 2.0 / (M.col(0).norm() + M.col(1).norm());
  if (!std::isfinite(lambda)) return fallback;
  if (M(2, 2) * lambda < 0) lambda = -lambda;  // the target in front of the camera
  const Eigen::Matrix<double, 3, 2> A = lambda * M.leftCols<2>();
  const Eigen::JacobiSVD<Eigen::Matrix<double, 3, 2>> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix<double, 3, 2> R12 = svd.matrixU().leftCols<2>() * svd.matrixV().transpose();
  Eigen::Matrix3d R;
  R.col(0) = R12.col(0);
  R.col(1) = R12.col(1);
  R.col(2) = R12.col(0).cross(R12.col(1));
  const Eigen::Vector3d t = lambda * M.col(2);
  if (!R.allFinite() || !t.allFinite()) return fallback;
  return Pose(R, t);
}

Eigen::VectorXd PoseWarp::drawPerturbation(const WarpState& reference, double fraction, Rng& rng) const {
  const double W = std::max(width_m_, height_m_);
  const Eigen::Vector3d centre = reference.cMo.translation();  // target centre in the camera frame
  const double Z = centre.norm();
  const Eigen::Vector3d v_centre(rng.uniform(-fraction * W, fraction * W), rng.uniform(-fraction * W, fraction * W),
                                 rng.uniform(-fraction * Z, fraction * Z));
  const Eigen::Vector3d w(rng.uniform(-0.5 * fraction, 0.5 * fraction), rng.uniform(-0.5 * fraction, 0.5 * fraction),
                          rng.uniform(-fraction, fraction));
  // Velocity of the camera origin for a motion whose rotation is about the centre.
  Eigen::VectorXd d(6);
  d << v_centre - w.cross(centre), w;
  return d;
}

double PoseWarp::cornerMotion(const WarpState& reference, const Eigen::VectorXd& dtheta) const {
  return cornerError(imageCorners(reference), imageCorners(perturb(reference, dtheta)));
}

}  // namespace invjac
