#include "invjac/learn/missing_features.hpp"

#include <stdexcept>
#include <string>

namespace invjac {

Eigen::MatrixXd ridgePrecision(const Eigen::MatrixXd& dX, double ridge) {
  if (!(ridge > 0)) throw std::invalid_argument("ridgePrecision: the ridge must be > 0, got " + std::to_string(ridge));
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(dX.rows(), dX.rows()) * ridge;
  G.selfadjointView<Eigen::Lower>().rankUpdate(dX);
  const Eigen::LLT<Eigen::MatrixXd> llt(G.selfadjointView<Eigen::Lower>());
  if (llt.info() != Eigen::Success) throw std::runtime_error("ridgePrecision: dX dXᵀ + ridge I is not positive definite");
  return llt.solve(Eigen::MatrixXd::Identity(dX.rows(), dX.rows()));
}

void MissingFeatureImputer::fill(const Eigen::MatrixXf& P, const std::vector<int>& missing, Eigen::VectorXf& dx) {
  const Eigen::Index m = dx.size();
  if (P.rows() != m || P.cols() != m)
    throw std::invalid_argument("MissingFeatureImputer: precision matrix does not match the feature vector");
  const Eigen::Index k = static_cast<Eigen::Index>(missing.size());
  if (k == 0) return;
  for (int o : missing)
    if (o < 0 || o >= m) throw std::invalid_argument("MissingFeatureImputer: missing index out of range");
  for (int o : missing) dx(o) = 0.0f;
  if (k == m) return;  // nothing to predict from
  if (precision_ != P.data() || missing_ != missing) {
    Eigen::MatrixXf Poo(k, k);
    for (Eigen::Index j = 0; j < k; ++j)
      for (Eigen::Index i = 0; i < k; ++i) Poo(i, j) = P(missing[i], missing[j]);
    llt_.compute(Poo);
    pivoted_ = llt_.info() != Eigen::Success;
    if (pivoted_) ldlt_.compute(Poo.cast<double>());
    precision_ = P.data();
    missing_ = missing;
  }
  // P is symmetric: row o of P is column o, contiguous in Eigen's layout.
  Eigen::VectorXf y(k);
  for (Eigen::Index i = 0; i < k; ++i) y(i) = P.col(missing[i]).dot(dx);
  const Eigen::VectorXf xo =
      pivoted_ ? Eigen::VectorXf(ldlt_.solve(y.cast<double>()).cast<float>()) : Eigen::VectorXf(llt_.solve(y));
  for (Eigen::Index i = 0; i < k; ++i) dx(missing[i]) = -xo(i);
}

}  // namespace invjac
