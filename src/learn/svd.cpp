#include "svd.hpp"

#include <Eigen/SVD>

namespace invjac {

ThinSvd thinSvd(const Eigen::MatrixXd& A) {
  Eigen::BDCSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  return {svd.matrixU(), svd.singularValues(), svd.matrixV()};
}

Eigen::VectorXd singularValues(const Eigen::MatrixXd& A) { return Eigen::BDCSVD<Eigen::MatrixXd>(A).singularValues(); }

}  // namespace invjac
