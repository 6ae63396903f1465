#pragma once
// The classical side: finite-difference Jacobian J_f, the Moore-Penrose
// pseudo-inverse J⁺, and the paper's numeric pseudo-inverse J_n = (dX dTheta⁺)⁺.
#include <Eigen/Core>

#include "invjac/learn/learner.hpp"

namespace invjac {

// Central differences (f(t + h e_i) - f(t - h e_i)) / 2h. step <= 0 picks
// h_i = cbrt(eps) * max(1, |t_i|), which balances truncation and round-off.
Eigen::MatrixXd finiteDifferenceJacobian(const VectorFunction& f, const Eigen::VectorXd& theta, double step = -1.0);

// Moore-Penrose pseudo-inverse via SVD; singular values below tolerance
// (negative: max(rows, cols) * eps * sigma_max) are treated as zero.
Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& A, double tolerance = -1.0);

// J_n = (dX dTheta⁺)⁺: the pseudo-inverse of the Jacobian estimated linearly
// from the same samples (the paper's "numeric" pseudo-inverse).
Eigen::MatrixXd numericPseudoInverse(const Eigen::MatrixXd& dTheta, const Eigen::MatrixXd& dX);

// Numerical rank with the same default tolerance as pseudoInverse.
int numericalRank(const Eigen::MatrixXd& A, double tolerance = -1.0);

}  // namespace invjac
