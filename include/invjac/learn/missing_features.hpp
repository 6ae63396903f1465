#pragma once
// Predicting from the features that are present, without relearning.
//
// A ridge-regression predictor J = dTheta dXᵀ P, with the precision matrix
// P = (dX dXᵀ + rho I)⁻¹ (m x m), can be restricted to a subset S of its m
// features (the others, O, occluded or outside the image): the predictor
// learned on the rows S of dX alone, J_S = dTheta dX_Sᵀ (dX_S dX_Sᵀ + rho I)⁻¹,
// gives exactly J applied to the full vector whose missing entries are
//
//     x_O = -(P_OO)⁻¹ P_OS x_S
//
// (block inverse of P: (G_SS)⁻¹ = P_SS - P_SO P_OO⁻¹ P_OS). The cost is
// O(k m + k³) for k missing features, against O(m² N) to relearn.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

namespace invjac {

// P = (dX dXᵀ + ridge I)⁻¹ for dX m x N. Throws std::invalid_argument for
// ridge <= 0 (P would not exist for rank-deficient dX).
Eigen::MatrixXd ridgePrecision(const Eigen::MatrixXd& dX, double ridge);

class MissingFeatureImputer {
 public:
  // Overwrites dx(missing) with -(P_OO)⁻¹ P_OS dx_S; whatever dx held there
  // is ignored. missing: distinct indices in [0, m). The factorisation of
  // P_OO is kept while the same P and missing set come back (a cascade
  // level's iterations usually see the same occluded samples).
  void fill(const Eigen::MatrixXf& precision, const std::vector<int>& missing, Eigen::VectorXf& dx);

 private:
  const float* precision_ = nullptr;
  std::vector<int> missing_;
  // P_OO is a principal block of a positive definite matrix: Cholesky in
  // P's own single precision (blocked, several times faster than a pivoted
  // LDLT in double at the 100-200 missing samples of a robust pass on a
  // lost frame), with the LDLT kept for a block that rounding has left
  // indefinite.
  Eigen::LLT<Eigen::MatrixXf> llt_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
  bool pivoted_ = false;
};

}  // namespace invjac
