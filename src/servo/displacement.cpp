#include "invjac/servo/displacement.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace invjac {
namespace {

void checkRange(double value, const char* name) {
  if (!std::isfinite(value) || value < 0)
    throw std::invalid_argument(std::string("displacement distribution: ") + name +
                                " must be finite and non-negative, got " + std::to_string(value));
}

Eigen::Vector3d unitVector(Rng& rng) {
  // Normalised Gaussian: uniform on the sphere.
  for (;;) {
    const Eigen::Vector3d g(rng.normal(), rng.normal(), rng.normal());
    const double n = g.norm();
    if (n > 1e-9) return g / n;
  }
}

Eigen::Vector3d drawVector(DisplacementDistribution::Shape shape, double max, Rng& rng) {
  if (shape == DisplacementDistribution::Shape::Box)
    return {rng.uniform(-max, max), rng.uniform(-max, max), rng.uniform(-max, max)};
  const Eigen::Vector3d u = unitVector(rng);
  return max * std::cbrt(rng.uniform()) * u;
}

}  // namespace

void DisplacementDistribution::validate() const {
  checkRange(max_rotation_rad, "max_rotation");
  checkRange(max_translation_m, "max_translation");
  checkRange(max_roll_rad, "max_roll");
  if (!(roll_fraction >= 0 && roll_fraction <= 1))
    throw std::invalid_argument("displacement distribution: roll_fraction must be in [0, 1]");
  if (!(target_depth_m > 0) || !std::isfinite(target_depth_m))
    throw std::invalid_argument("displacement distribution: target_depth_m must be positive");
  if (max_rotation_rad == 0 && max_translation_m == 0 && max_roll_rad == 0)
    throw std::invalid_argument("displacement distribution: all ranges are zero");
}

std::string DisplacementDistribution::describe() const {
  std::ostringstream s;
  s.precision(17);
  s << "shape=" << (shape == Shape::Ball ? "ball" : "box") << ";centre=" << (centre == Centre::Target ? "target" : "camera")
    << ";rot=" << max_rotation_rad << ";trans=" << max_translation_m << ";roll=" << max_roll_rad << ";roll_fraction=" << roll_fraction
    << ";depth=" << target_depth_m;
  return s.str();
}

Pose orbitDisplacement(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double depth) {
  const Eigen::Vector3d p(0, 0, depth);
  // X -> R (X - p) + p + t: rotation about p, then translation.
  return Pose(R, p - R * p + t);
}

Pose drawDisplacement(const DisplacementDistribution& dist, Rng& rng) {
  const Eigen::Vector3d w = drawVector(dist.shape, dist.max_rotation_rad, rng);
  const Eigen::Vector3d t = drawVector(dist.shape, dist.max_translation_m, rng);
  Eigen::Matrix3d R = rotationExp(w);
  if (dist.max_roll_rad > 0 && rng.uniform() < dist.roll_fraction) R = R * rotationExp(Eigen::Vector3d(0, 0, rng.uniform(-dist.max_roll_rad, dist.max_roll_rad)));
  if (dist.centre == DisplacementDistribution::Centre::Target) return orbitDisplacement(R, t, dist.target_depth_m);
  return Pose(R, t);
}

FunctionSampler displacementSampler(const DisplacementDistribution& dist) {
  dist.validate();
  return FunctionSampler(6, [dist](Rng& rng) -> Eigen::VectorXd { return drawDisplacement(dist, rng).log(); });
}

}  // namespace invjac
