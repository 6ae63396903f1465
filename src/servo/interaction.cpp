#include "invjac/servo/interaction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace invjac {

Matrix26d pointInteractionMatrix(double x, double y, double Z) {
  if (!(Z > 0) || !std::isfinite(Z))
    throw std::invalid_argument("point interaction matrix: depth must be positive and finite, got " +
                                std::to_string(Z));
  const double iz = 1.0 / Z;
  Matrix26d L;
  L << -iz, 0, x * iz, x * y, -(1 + x * x), y,  //
      0, -iz, y * iz, 1 + y * y, -x * y, -x;
  return L;
}

Eigen::MatrixXd pointsInteractionMatrix(const Eigen::VectorXd& xy, const std::vector<double>& depths) {
  if (xy.size() != 2 * static_cast<Eigen::Index>(depths.size()))
    throw std::invalid_argument("points interaction matrix: " + std::to_string(xy.size()) +
                                " coordinates for " + std::to_string(depths.size()) + " depths");
  Eigen::MatrixXd L(xy.size(), 6);
  for (std::size_t k = 0; k < depths.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(2 * k);
    L.block<2, 6>(i, 0) = pointInteractionMatrix(xy(i), xy(i + 1), depths[k]);
  }
  return L;
}

Vector6d luminanceInteractionRow(double x, double y, double Z, double Ix, double Iy) {
  const Matrix26d L = pointInteractionMatrix(x, y, Z);
  return -(Ix * L.row(0) + Iy * L.row(1)).transpose();
}

double planeDepth(const Pose& cMo, double x, double y) {
  // Plane of the target in the camera frame: n . X = d with n the target's Z
  // axis and d = n . t.
  const Eigen::Vector3d n = cMo.rotation().col(2);
  const double d = n.dot(cMo.translation());
  const double denom = n.dot(Eigen::Vector3d(x, y, 1.0));
  if (std::abs(denom) < 1e-12) throw std::invalid_argument("plane depth: viewing ray is parallel to the target plane");
  const double Z = d / denom;
  if (!(Z > 0)) throw std::invalid_argument("plane depth: the target plane is behind the camera along this ray");
  return Z;
}

}  // namespace invjac
