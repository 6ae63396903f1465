#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "invjac/core/random.hpp"
#include "invjac/learn/jacobian.hpp"
#include "invjac/learn/learner.hpp"
#include "invjac/learn/missing_features.hpp"

using namespace invjac;

namespace {

Eigen::MatrixXd randomMatrix(int rows, int cols, std::uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) M(i, j) = rng.uniform(-1, 1);
  return M;
}

VectorFunction linear(const Eigen::MatrixXd& A) {
  return [A](const Eigen::VectorXd& t) -> Eigen::VectorXd { return A * t; };
}

template <typename Fn>
void expectInvalidArgument(Fn fn, const std::string& fragment) {
  try {
    fn();
    FAIL() << "expected std::invalid_argument mentioning '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Learner, RecoversExactInverseOfRandomLinearMap) {
  const Eigen::MatrixXd A = randomMatrix(12, 4, 7);  // m = 12 features, n = 4 parameters
  LearnOptions o;
  o.samples = 30;
  o.heldout_samples = 50;
  const auto r = learnInverseJacobian(linear(A), Eigen::VectorXd::Zero(4), UniformBoxSampler(Eigen::Vector4d::Ones()), o);
  ASSERT_EQ(r.J.rows(), 4);
  ASSERT_EQ(r.J.cols(), 12);
  // J⊕ A = I: the learned map is a left inverse of f.
  EXPECT_LT((r.J * A - Eigen::Matrix4d::Identity()).norm(), 1e-12);
  EXPECT_EQ(r.diagnostics.rank, 4);
  EXPECT_LT(r.diagnostics.train_residual, 1e-13);
  EXPECT_GE(r.diagnostics.heldout_residual, 0);
  EXPECT_LT(r.diagnostics.heldout_residual, 1e-13);
  EXPECT_NEAR((r.J - pseudoInverse(A)).norm(), 0, 1e-11);  // J⊕ = A⁺ for a linear map of full column rank
}

TEST(Learner, GramSolverAgreesWithSvd) {
  const Eigen::MatrixXd A = randomMatrix(40, 6, 3);
  auto f = [A](const Eigen::VectorXd& t) -> Eigen::VectorXd {
    return A * t + 0.1 * A * t.array().square().matrix();
  };
  LearnOptions o;
  o.samples = 400;
  const auto svd = learnInverseJacobian(f, Eigen::VectorXd::Zero(6), GaussianSampler(Eigen::VectorXd::Constant(6, 0.3)), o);
  o.solver = LearnSolver::Gram;
  const auto gram = learnInverseJacobian(f, Eigen::VectorXd::Zero(6), GaussianSampler(Eigen::VectorXd::Constant(6, 0.3)), o);
  EXPECT_LT((svd.J - gram.J).norm() / svd.J.norm(), 1e-6);
  EXPECT_EQ(svd.diagnostics.rank, gram.diagnostics.rank);
  EXPECT_NEAR(svd.diagnostics.singular_values[0], gram.diagnostics.singular_values[0],
              1e-9 * svd.diagnostics.singular_values[0]);
}

TEST(Learner, NormalEquationsAgreeWithTheSvdUnderARidge) {
  const Eigen::MatrixXd A = randomMatrix(40, 6, 5);
  auto f = [A](const Eigen::VectorXd& t) -> Eigen::VectorXd {
    Eigen::VectorXd x = A * t;  // plus a mild non-linearity, so the fit has a residual
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 0.2 * t[i % 6] * t[i % 6];
    return x;
  };
  LearnOptions o;
  o.samples = 300;
  o.relative_ridge = 1e-3;
  const GaussianSampler sampler(Eigen::VectorXd::Constant(6, 0.3));
  const auto svd = learnInverseJacobian(f, Eigen::VectorXd::Zero(6), sampler, o);
  o.solver = LearnSolver::NormalEquations;
  const auto normal = learnInverseJacobian(f, Eigen::VectorXd::Zero(6), sampler, o);
  o.solver = LearnSolver::NormalEquationsFloat;
  const auto single = learnInverseJacobian(f, Eigen::VectorXd::Zero(6), sampler, o);
  EXPECT_LT((normal.J - svd.J).norm() / svd.J.norm(), 1e-9);
  // Measured 7.4e-4 here, 2.4e-3 on the servo stages (invjac-learn-servo).
  EXPECT_LT((single.J - svd.J).norm() / svd.J.norm(), 5e-3);
  EXPECT_GT((single.J - svd.J).norm(), 0.0);  // the products really are in single precision
  EXPECT_EQ(normal.diagnostics.singular_values.size(), 0);
  EXPECT_NEAR(normal.diagnostics.train_residual, svd.diagnostics.train_residual, 1e-9);
  // More features than samples: the samples side gives the same answer.
  o.samples = 30;
  o.solver = LearnSolver::SVD;
  const auto few_svd = learnInverseJacobian(f, Eigen::VectorXd::Zero(6), sampler, o);
  o.solver = LearnSolver::NormalEquations;
  const auto few = learnInverseJacobian(f, Eigen::VectorXd::Zero(6), sampler, o);
  EXPECT_LT((few.J - few_svd.J).norm() / few_svd.J.norm(), 1e-9);
}

TEST(Learner, RankDeficientFeaturesGiveFiniteMinimumNormSolution) {
  // Features depend on t0 + t1 only: dX has rank 1 whatever N is.
  auto f = [](const Eigen::VectorXd& t) -> Eigen::VectorXd {
    const double s = t[0] + t[1];
    return Eigen::Vector3d(s, 2 * s, -s);
  };
  // Without a ridge the normal-equation solvers are Gram: the same truncation.
  for (LearnSolver solver : {LearnSolver::SVD, LearnSolver::Gram, LearnSolver::NormalEquations,
                             LearnSolver::NormalEquationsFloat}) {
    LearnOptions o;
    o.samples = 20;
    o.solver = solver;
    const auto r = learnInverseJacobian(f, Eigen::VectorXd::Zero(2), UniformBoxSampler(Eigen::Vector2d(1, 1)), o);
    EXPECT_TRUE(r.J.allFinite());
    EXPECT_EQ(r.diagnostics.rank, 1);
    EXPECT_TRUE(std::isfinite(r.diagnostics.condition_number()));
    // The identifiable combination t0 + t1 is still predicted exactly.
    const Eigen::Vector3d dx = f(Eigen::Vector2d(0.3, 0.1));
    EXPECT_NEAR((r.J * dx).sum(), 0.4, 1e-10);
  }
}

TEST(Learner, AllZeroFeaturesGiveZeroJacobianNotNaN) {
  auto f = [](const Eigen::VectorXd&) -> Eigen::VectorXd { return Eigen::VectorXd::Constant(5, 3.0); };
  for (LearnSolver solver : {LearnSolver::SVD, LearnSolver::Gram, LearnSolver::NormalEquations,
                             LearnSolver::NormalEquationsFloat}) {
    LearnOptions o;
    o.samples = 10;
    o.solver = solver;
    const auto r = learnInverseJacobian(f, Eigen::VectorXd::Zero(2), UniformBoxSampler(Eigen::Vector2d(1, 1)), o);
    EXPECT_TRUE(r.J.allFinite());
    EXPECT_EQ(r.J.norm(), 0.0);
    EXPECT_EQ(r.diagnostics.rank, 0);
  }
}

TEST(Learner, RidgeShrinksTowardsZero) {
  const Eigen::MatrixXd A = randomMatrix(10, 3, 11);
  LearnOptions o;
  o.samples = 50;
  const auto plain = learnInverseJacobian(linear(A), Eigen::VectorXd::Zero(3), UniformBoxSampler(Eigen::Vector3d::Ones()), o);
  o.ridge = 100.0;
  const auto ridged = learnInverseJacobian(linear(A), Eigen::VectorXd::Zero(3), UniformBoxSampler(Eigen::Vector3d::Ones()), o);
  EXPECT_LT(ridged.J.norm(), plain.J.norm());
  EXPECT_GT(ridged.diagnostics.train_residual, plain.diagnostics.train_residual);
}

// The ridge relative to the data is rho = relative_ridge * |dX|^2 / m: the
// same solution as that absolute ridge, reported in the diagnostics.
TEST(Learner, RelativeRidgeScalesWithTheFeatures) {
  const Eigen::MatrixXd A = 50.0 * randomMatrix(12, 3, 5);
  LearnOptions o;
  o.samples = 40;
  o.relative_ridge = 1e-2;
  o.keep_samples = true;
  const UniformBoxSampler box(Eigen::Vector3d(1, 1, 1));
  const LearnResult rel = learnInverseJacobian(linear(A), Eigen::Vector3d::Zero(), box, o);
  const double rho = 1e-2 * rel.dX.squaredNorm() / 12.0;
  EXPECT_NEAR(rel.diagnostics.ridge, rho, 1e-12 * rho);
  LearnOptions a = o;
  a.relative_ridge = 0;
  a.ridge = rho;
  const LearnResult abs = learnInverseJacobian(linear(A), Eigen::Vector3d::Zero(), box, a);
  EXPECT_LT((rel.J - abs.J).norm(), 1e-12 * abs.J.norm());
  // Scaling the features scales rho with them: the shrinkage stays the same.
  const LearnResult scaled = learnInverseJacobian(linear(10.0 * A), Eigen::Vector3d::Zero(), box, o);
  EXPECT_LT((10.0 * scaled.J - rel.J).norm(), 1e-9 * rel.J.norm());
  o.relative_ridge = -1;
  expectInvalidArgument([&] { learnInverseJacobian(linear(A), Eigen::Vector3d::Zero(), box, o); }, "relative ridge");
}

// A sub-stream of the seed is a draw of its own, the same every time.
TEST(Learner, SubStreamsAreDistinctAndReproducible) {
  const Eigen::MatrixXd A = randomMatrix(6, 2, 3);
  const UniformBoxSampler box(Eigen::Vector2d(1, 1));
  LearnOptions o;
  o.samples = 10;
  o.keep_samples = true;
  o.seed = 4;
  const Eigen::MatrixXd plain = learnInverseJacobian(linear(A), Eigen::Vector2d::Zero(), box, o).dTheta;
  o.stream = 0;
  const Eigen::MatrixXd s0 = learnInverseJacobian(linear(A), Eigen::Vector2d::Zero(), box, o).dTheta;
  o.stream = 1;
  const Eigen::MatrixXd s1 = learnInverseJacobian(linear(A), Eigen::Vector2d::Zero(), box, o).dTheta;
  const Eigen::MatrixXd s1_again = learnInverseJacobian(linear(A), Eigen::Vector2d::Zero(), box, o).dTheta;
  EXPECT_EQ(s1, s1_again);
  EXPECT_EQ(s0, box.draw(10, Rng::deriveSeed(4, 0)));
  EXPECT_GT((s0 - plain).norm(), 0.1);
  EXPECT_GT((s1 - s0).norm(), 0.1);
}

TEST(Learner, DeterministicWhateverTheThreadCount) {
  const Eigen::MatrixXd A = randomMatrix(30, 5, 5);
  auto f = [A](const Eigen::VectorXd& t) -> Eigen::VectorXd { return (A * t).array().sin().matrix(); };
  LearnOptions o;
  o.samples = 257;
  o.seed = 99;
  o.keep_samples = true;
  o.threads = 1;
  const auto one = learnInverseJacobian(f, Eigen::VectorXd::Zero(5), UniformBoxSampler(Eigen::VectorXd::Constant(5, 0.5)), o);
  for (int threads : {2, 3, 8}) {
    o.threads = threads;
    const auto many = learnInverseJacobian(f, Eigen::VectorXd::Zero(5), UniformBoxSampler(Eigen::VectorXd::Constant(5, 0.5)), o);
    EXPECT_EQ(one.dTheta, many.dTheta);
    EXPECT_EQ(one.dX, many.dX);
    EXPECT_EQ(one.J, many.J) << threads << " threads";
  }
  o.seed = 100;
  const auto other = learnInverseJacobian(f, Eigen::VectorXd::Zero(5), UniformBoxSampler(Eigen::VectorXd::Constant(5, 0.5)), o);
  EXPECT_NE(one.dTheta, other.dTheta);
}

TEST(Learner, AbsorbsNonLinearityBetterThanPseudoInverse) {
  // The paper's point: on a non-linear f, J⊕ learned over the range predicts
  // large perturbations better than the pseudo-inverse of the local Jacobian.
  auto f = [](const Eigen::VectorXd& t) -> Eigen::VectorXd {
    Eigen::VectorXd x(6);
    x << t[0], t[1], t[0] * t[0], t[1] * t[1], t[0] * t[1], std::sin(t[0]) + t[1] * t[1] * t[1];
    return x;
  };
  LearnOptions o;
  o.samples = 500;
  o.heldout_samples = 500;
  const auto r = learnInverseJacobian(f, Eigen::VectorXd::Zero(2), UniformBoxSampler(Eigen::Vector2d(1, 1)), o);
  const Eigen::MatrixXd jplus = pseudoInverse(finiteDifferenceJacobian(f, Eigen::VectorXd::Zero(2)));
  const Eigen::MatrixXd dTheta = UniformBoxSampler(Eigen::Vector2d(1, 1)).draw(500, 12345);
  const Eigen::MatrixXd dX = featureDifferences(f, Eigen::VectorXd::Zero(2), f(Eigen::VectorXd::Zero(2)), dTheta);
  EXPECT_LT(predictionResidual(r.J, dTheta, dX), 0.5 * predictionResidual(jplus, dTheta, dX));
}

TEST(Learner, BadArgumentsNameTheProblem) {
  const Eigen::MatrixXd A = randomMatrix(4, 2, 1);
  const UniformBoxSampler box(Eigen::Vector2d(1, 1));
  LearnOptions o;
  o.samples = 0;
  expectInvalidArgument([&] { learnInverseJacobian(linear(A), Eigen::VectorXd::Zero(2), box, o); }, "N >= 1");
  o.samples = 10;
  expectInvalidArgument([&] { learnInverseJacobian(linear(A), Eigen::VectorXd::Zero(3), box, o); }, "dimension");
  expectInvalidArgument([&] { learnInverseJacobian(linear(A), Eigen::VectorXd(), box, o); }, "theta0 is empty");
  auto nan_f = [](const Eigen::VectorXd& t) -> Eigen::VectorXd {
    return Eigen::Vector2d(t[0] > 0.5 ? std::nan("") : t[0], t[1]);
  };
  expectInvalidArgument([&] { learnInverseJacobian(nan_f, Eigen::VectorXd::Zero(2), box, o); }, "NaN or Inf for sample");
  int calls = 0;
  auto varying = [&calls](const Eigen::VectorXd& t) -> Eigen::VectorXd {
    return ++calls == 1 ? Eigen::VectorXd(t) : Eigen::VectorXd(Eigen::Vector3d::Zero());
  };
  o.threads = 1;
  expectInvalidArgument([&] { learnInverseJacobian(varying, Eigen::VectorXd::Zero(2), box, o); }, "features for sample");
  o.ridge = -1;
  expectInvalidArgument([&] { learnInverseJacobian(linear(A), Eigen::VectorXd::Zero(2), box, o); }, "ridge");
  expectInvalidArgument([&] { UniformBoxSampler(Eigen::VectorXd()); }, "empty");
  expectInvalidArgument([&] { UniformBoxSampler(Eigen::Vector2d(0, 0)); }, "all ranges are zero");
  expectInvalidArgument([&] { UniformBoxSampler(Eigen::Vector2d(1, -1)); }, "non-negative");
  expectInvalidArgument([&] { GaussianSampler(Eigen::Vector2d(1, std::nan(""))); }, "finite");
  expectInvalidArgument([&] { GivenPerturbations(Eigen::MatrixXd::Ones(2, 3)).draw(4, 0); }, "only 3 given");
  expectInvalidArgument([&] { solveInverseJacobian(Eigen::MatrixXd::Ones(2, 3), Eigen::MatrixXd::Ones(4, 5)); },
                        "samples");
  expectInvalidArgument([&] { box.draw(0, 1); }, "N >= 1");
}

TEST(Learner, GivenPerturbationsAreUsedAsIs) {
  Eigen::MatrixXd d(2, 3);
  d << 1, 0, 1, 0, 1, 1;
  const Eigen::MatrixXd A = randomMatrix(3, 2, 4);
  LearnOptions o;
  o.samples = 3;
  o.keep_samples = true;
  const auto r = learnInverseJacobian(linear(A), Eigen::VectorXd::Zero(2), GivenPerturbations(d), o);
  EXPECT_EQ(r.dTheta, d);
  EXPECT_LT((r.J * A - Eigen::Matrix2d::Identity()).norm(), 1e-12);
}

TEST(Jacobian, CentralDifferencesMatchAnalyticJacobian) {
  auto f = [](const Eigen::VectorXd& t) -> Eigen::VectorXd {
    return Eigen::Vector3d(std::sin(t[0]) * t[1], std::exp(t[1]), t[0] * t[0] * t[1]);
  };
  const Eigen::Vector2d t(0.7, -1.3);
  Eigen::Matrix<double, 3, 2> J;
  J << std::cos(t[0]) * t[1], std::sin(t[0]), 0, std::exp(t[1]), 2 * t[0] * t[1], t[0] * t[0];
  EXPECT_LT((finiteDifferenceJacobian(f, t) - J).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Jacobian, PseudoInverseSatisfiesPenroseConditions) {
  Eigen::MatrixXd A = randomMatrix(6, 4, 21);
  A.col(3) = A.col(0) + A.col(1);  // rank 3
  const Eigen::MatrixXd P = pseudoInverse(A);
  EXPECT_EQ(numericalRank(A), 3);
  EXPECT_LT((A * P * A - A).norm(), 1e-12);
  EXPECT_LT((P * A * P - P).norm(), 1e-12);
  EXPECT_LT(((A * P).transpose() - A * P).norm(), 1e-12);
  EXPECT_LT(((P * A).transpose() - P * A).norm(), 1e-12);
}

TEST(Jacobian, NumericPseudoInverseOfLinearDataIsThePseudoInverse) {
  const Eigen::MatrixXd A = randomMatrix(8, 3, 2);
  const Eigen::MatrixXd dTheta = UniformBoxSampler(Eigen::Vector3d::Ones()).draw(20, 1);
  const Eigen::MatrixXd Jn = numericPseudoInverse(dTheta, A * dTheta);
  EXPECT_LT((Jn - pseudoInverse(A)).norm(), 1e-11);
}

TEST(Random, StreamsAreReproducibleAndDistinct) {
  Rng a = Rng::stream(5, 0), b = Rng::stream(5, 0), c = Rng::stream(5, 1);
  const auto x = a.next();
  EXPECT_EQ(x, b.next());
  EXPECT_NE(x, c.next());
  Rng r(1);
  double sum = 0, sq = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double v = r.normal();
    sum += v;
    sq += v * v;
  }
  EXPECT_NEAR(sum / n, 0, 0.03);
  EXPECT_NEAR(sq / n, 1, 0.04);
  for (int i = 0; i < 1000; ++i) {
    const double u = r.uniform(-2, 3);
    ASSERT_GE(u, -2);
    ASSERT_LT(u, 3);
  }
}

namespace {

// Features with a mild non-linearity: dX has the rank of the hidden
// monomials (6 linear + 6 squares = 12) below its 40 rows.
VectorFunction quadraticFeatures(const Eigen::MatrixXd& A) {
  return [A](const Eigen::VectorXd& t) -> Eigen::VectorXd {
    Eigen::VectorXd x = A * t;
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += A(i, (i + 1) % 6) * t[i % 6] * t[i % 6];
    return x;
  };
}

}  // namespace

// The normal-equation solvers hand out the precision matrix of their own
// factorisation (what the missing-feature imputer needs), J = dTheta dXᵀ P,
// and a rank from pivoted LDLT that matches the SVD's.
TEST(Learner, NormalEquationsGiveThePrecisionMatrixAndTheRank) {
  const Eigen::MatrixXd A = randomMatrix(40, 6, 9);
  const GaussianSampler sampler(Eigen::VectorXd::Constant(6, 0.3));
  LearnOptions o;
  o.samples = 300;
  o.relative_ridge = 1e-3;
  o.keep_samples = true;
  const auto svd = learnInverseJacobian(quadraticFeatures(A), Eigen::VectorXd::Zero(6), sampler, o);
  ASSERT_EQ(svd.diagnostics.rank, 12);
  o.keep_precision = true;
  for (const LearnSolver solver : {LearnSolver::NormalEquations, LearnSolver::NormalEquationsFloat, LearnSolver::SVD}) {
    o.solver = solver;
    const auto r = learnInverseJacobian(quadraticFeatures(A), Eigen::VectorXd::Zero(6), sampler, o);
    const Eigen::MatrixXd P = ridgePrecision(r.dX, r.diagnostics.ridge);
    ASSERT_EQ(r.precision.rows(), 40);
    const double tol = solver == LearnSolver::NormalEquationsFloat ? 5e-3 : 1e-9;
    EXPECT_LT((r.precision - P).norm() / P.norm(), tol) << static_cast<int>(solver);
    EXPECT_LT((r.J - svd.J).norm() / svd.J.norm(), tol) << static_cast<int>(solver);
    EXPECT_EQ(r.diagnostics.rank, 12) << static_cast<int>(solver);
    ASSERT_EQ(r.diagnostics.explained.size(), 6);
    for (Eigen::Index i = 0; i < 6; ++i) {
      EXPECT_GT(r.diagnostics.explained(i), 0.9);
      EXPECT_LE(r.diagnostics.explained(i), 1.0);
    }
  }
  // J = dTheta dXᵀ P: the predictor and the imputer's matrix agree exactly.
  o.solver = LearnSolver::NormalEquations;
  const auto n = learnInverseJacobian(quadraticFeatures(A), Eigen::VectorXd::Zero(6), sampler, o);
  EXPECT_LT((n.J - n.dTheta * n.dX.transpose() * n.precision).norm() / n.J.norm(), 1e-12);
  // Without a ridge there is no precision matrix.
  o.relative_ridge = 0;
  EXPECT_EQ(learnInverseJacobian(quadraticFeatures(A), Eigen::VectorXd::Zero(6), sampler, o).precision.size(), 0);
}

TEST(Learner, PivotedRankSeesRankDeficiencyUnderARidge) {
  // Features depend on t0 + t1 only: rank 1, whatever the ridge does to the solve.
  auto f = [](const Eigen::VectorXd& t) -> Eigen::VectorXd {
    const double s = t[0] + t[1];
    return Eigen::Vector3d(s, 2 * s, -s);
  };
  for (const LearnSolver solver : {LearnSolver::NormalEquations, LearnSolver::NormalEquationsFloat}) {
    LearnOptions o;
    o.samples = 50;
    o.relative_ridge = 1e-3;
    o.solver = solver;
    const auto r = learnInverseJacobian(f, Eigen::VectorXd::Zero(2), UniformBoxSampler(Eigen::Vector2d(1, 1)), o);
    EXPECT_EQ(r.diagnostics.rank, 1);
    // Only the sum is observable: each parameter is half explained.
    EXPECT_NEAR(r.diagnostics.explained(0), 0.5, 0.1);
  }
}
