#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <random>

#include "invjac/learn/missing_features.hpp"

namespace invjac {
namespace {

Eigen::MatrixXd randomMatrix(Eigen::Index r, Eigen::Index c, std::mt19937& g) {
  std::normal_distribution<double> n;
  Eigen::MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = n(g);
  return M;
}

TEST(MissingFeatures, PrecisionInvertsTheRidgeGram) {
  std::mt19937 g(3);
  const Eigen::MatrixXd dX = randomMatrix(12, 5, g);  // rank 5 < 12: only the ridge makes it invertible
  const Eigen::MatrixXd P = ridgePrecision(dX, 0.1);
  const Eigen::MatrixXd G = dX * dX.transpose() + 0.1 * Eigen::MatrixXd::Identity(12, 12);
  EXPECT_LT((G * P - Eigen::MatrixXd::Identity(12, 12)).norm(), 1e-9);
}

// The filled-in vector makes the full predictor equal to the predictor
// relearned on the present features alone.
TEST(MissingFeatures, FilledPredictionEqualsRelearningOnThePresentFeatures) {
  std::mt19937 g(7);
  const int m = 40, N = 90, n = 3;
  const double ridge = 0.5;
  const Eigen::MatrixXd dX = randomMatrix(m, N, g), dTheta = randomMatrix(n, N, g);
  const Eigen::MatrixXd P = ridgePrecision(dX, ridge);
  const Eigen::MatrixXd J = dTheta * dX.transpose() * P;
  const Eigen::MatrixXf Pf = P.cast<float>();
  MissingFeatureImputer imputer;
  for (const std::vector<int>& missing : {std::vector<int>{3}, std::vector<int>{0, 5, 6, 17, 30, 39},
                                          std::vector<int>{0, 5, 6, 17, 30, 39}, std::vector<int>{12, 2, 25}}) {
    std::vector<int> present;
    for (int k = 0; k < m; ++k)
      if (std::find(missing.begin(), missing.end(), k) == missing.end()) present.push_back(k);
    Eigen::MatrixXd dXs(static_cast<Eigen::Index>(present.size()), N);
    for (std::size_t i = 0; i < present.size(); ++i) dXs.row(static_cast<Eigen::Index>(i)) = dX.row(present[i]);
    const Eigen::MatrixXd Gs =
        dXs * dXs.transpose() + ridge * Eigen::MatrixXd::Identity(dXs.rows(), dXs.rows());
    const Eigen::MatrixXd Js = dTheta * dXs.transpose() * Gs.inverse();

    const Eigen::VectorXd x = randomMatrix(m, 1, g);
    Eigen::VectorXd xs(static_cast<Eigen::Index>(present.size()));
    for (std::size_t i = 0; i < present.size(); ++i) xs(static_cast<Eigen::Index>(i)) = x(present[i]);
    Eigen::VectorXf filled = x.cast<float>();
    for (int o : missing) filled(o) = 1e6f;  // garbage where the features are missing: must be ignored
    imputer.fill(Pf, missing, filled);
    const Eigen::VectorXd want = Js * xs, got = J * filled.cast<double>();
    EXPECT_LT((got - want).norm(), 1e-4 * (1.0 + want.norm())) << "missing " << missing.size();
    // Zeroing the missing features instead (the naive fix) is measurably different.
    Eigen::VectorXd zeroed = x;
    for (int o : missing) zeroed(o) = 0;
    EXPECT_GT((J * zeroed - want).norm(), 1e-3 * want.norm());
  }
}

TEST(MissingFeatures, BadArgumentsAreRefused) {
  std::mt19937 g(1);
  const Eigen::MatrixXd dX = randomMatrix(6, 10, g);
  EXPECT_THROW(ridgePrecision(dX, 0.0), std::invalid_argument);
  const Eigen::MatrixXf P = ridgePrecision(dX, 1.0).cast<float>();
  MissingFeatureImputer imputer;
  Eigen::VectorXf dx = Eigen::VectorXf::Ones(6);
  EXPECT_THROW(imputer.fill(P, {6}, dx), std::invalid_argument);
  Eigen::VectorXf wrong = Eigen::VectorXf::Ones(5);
  EXPECT_THROW(imputer.fill(P, {1}, wrong), std::invalid_argument);
  imputer.fill(P, {}, dx);
  EXPECT_EQ(dx, Eigen::VectorXf::Ones(6));
}

}  // namespace
}  // namespace invjac
