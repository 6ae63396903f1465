#pragma once
// One home for Eigen's BDCSVD (private to the learn module): it is by far
// the slowest template to compile, so it is instantiated in svd.cpp only.
#include <Eigen/Core>

namespace invjac {

struct ThinSvd {
  Eigen::MatrixXd U;  // rows x k, k = min(rows, cols)
  Eigen::VectorXd s;  // singular values, descending
  Eigen::MatrixXd V;  // cols x k
};

ThinSvd thinSvd(const Eigen::MatrixXd& A);
Eigen::VectorXd singularValues(const Eigen::MatrixXd& A);

}  // namespace invjac
