#include "invjac/learn/jacobian.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "svd.hpp"

namespace invjac {

Eigen::MatrixXd finiteDifferenceJacobian(const VectorFunction& f, const Eigen::VectorXd& theta, double step) {
  if (!f) throw std::invalid_argument("finiteDifferenceJacobian: no function given");
  if (theta.size() == 0) throw std::invalid_argument("finiteDifferenceJacobian: theta is empty");
  if (!theta.allFinite()) throw std::invalid_argument("finiteDifferenceJacobian: theta contains NaN or Inf");
  if (std::isnan(step)) throw std::invalid_argument("finiteDifferenceJacobian: step is NaN");
  const double base = std::cbrt(std::numeric_limits<double>::epsilon());
  Eigen::MatrixXd J;
  for (Eigen::Index i = 0; i < theta.size(); ++i) {
    const double h = step > 0 ? step : base * std::max(1.0, std::abs(theta[i]));
    Eigen::VectorXd tp = theta, tm = theta;
    tp[i] += h;
    tm[i] -= h;
    const Eigen::VectorXd fp = f(tp), fm = f(tm);
    if (fp.size() != fm.size() || fp.size() == 0)
      throw std::invalid_argument("finiteDifferenceJacobian: f returned inconsistent or empty outputs");
    if (!fp.allFinite() || !fm.allFinite())
      throw std::invalid_argument("finiteDifferenceJacobian: f returned NaN or Inf near theta");
    if (i == 0) J.resize(fp.size(), theta.size());
    if (fp.size() != J.rows()) throw std::invalid_argument("finiteDifferenceJacobian: f output size varies");
    // (tp - tm) rather than 2h: the actually representable step.
    J.col(i) = (fp - fm) / (tp[i] - tm[i]);
  }
  return J;
}

Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& A, double tolerance) {
  if (A.size() == 0) throw std::invalid_argument("pseudoInverse: empty matrix");
  if (!A.allFinite()) throw std::invalid_argument("pseudoInverse: matrix contains NaN or Inf");
  const ThinSvd svd = thinSvd(A);
  const Eigen::VectorXd& s = svd.s;
  const double tol = tolerance >= 0 ? tolerance
                                    : static_cast<double>(std::max(A.rows(), A.cols())) *
                                          std::numeric_limits<double>::epsilon() * (s.size() ? s[0] : 0.0);
  Eigen::VectorXd inv(s.size());
  for (Eigen::Index i = 0; i < s.size(); ++i) inv[i] = (s[i] > tol && s[i] > 0) ? 1.0 / s[i] : 0.0;
  return svd.V * inv.asDiagonal() * svd.U.transpose();
}

int numericalRank(const Eigen::MatrixXd& A, double tolerance) {
  if (A.size() == 0) return 0;
  if (!A.allFinite()) throw std::invalid_argument("numericalRank: matrix contains NaN or Inf");
  const Eigen::VectorXd s = singularValues(A);
  const double tol = tolerance >= 0 ? tolerance
                                    : static_cast<double>(std::max(A.rows(), A.cols())) *
                                          std::numeric_limits<double>::epsilon() * (s.size() ? s[0] : 0.0);
  int r = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (s[i] > tol && s[i] > 0) ++r;
  return r;
}

Eigen::MatrixXd numericPseudoInverse(const Eigen::MatrixXd& dTheta, const Eigen::MatrixXd& dX) {
  if (dTheta.cols() != dX.cols() || dX.cols() < 1)
    throw std::invalid_argument("numericPseudoInverse: dTheta and dX must have the same number (>= 1) of samples");
  const Eigen::MatrixXd Jn = dX * pseudoInverse(dTheta);  // linear Jacobian estimate, m x n
  return pseudoInverse(Jn);
}

}  // namespace invjac
