#include <stdexcept>

#include "invjac/core/random.hpp"
#include "invjac/learn/jacobian.hpp"
#include "invjac/learn/learner.hpp"
#include "invjac/paper/section2.hpp"

namespace invjac::paper {
namespace {

Eigen::VectorXd monomials(const Eigen::VectorXd& t) {
  Eigen::VectorXd m(5);
  m << t[0], t[1], t[0] * t[1], t[0] * t[0], t[1] * t[1];
  return m;
}

// Mean over samples of |C dx - dtheta| (the paper's table entries).
double meanError(const Eigen::MatrixXd& C, const Eigen::MatrixXd& dTheta, const Eigen::MatrixXd& dX) {
  return (C * dX - dTheta).colwise().norm().mean();
}

ResidualRow rowFor(const Eigen::MatrixXd& jplus, const Eigen::MatrixXd& joplus, const Eigen::MatrixXd& jtilde,
                   const Eigen::MatrixXd& dTheta, const Eigen::MatrixXd& dX) {
  return {meanError(jplus, dTheta, dX), meanError(joplus, dTheta, dX), meanError(jtilde, dTheta, dX)};
}

}  // namespace

QuadraticResult runQuadratic(const QuadraticOptions& s) {
  if (s.features < 1) throw std::invalid_argument("quadratic example: need at least one feature");
  QuadraticResult r;
  Rng rng(s.seed);
  r.A.resize(s.features, 5);
  for (int i = 0; i < s.features; ++i)
    for (int j = 0; j < 5; ++j) r.A(i, j) = rng.uniform(-1.0, 1.0);
  const Eigen::MatrixXd A = r.A;
  const VectorFunction f = [A](const Eigen::VectorXd& t) -> Eigen::VectorXd { return A * monomials(t); };
  const Eigen::VectorXd origin = Eigen::VectorXd::Zero(2);

  // J_f at the origin is the linear part; J̃⁺ inverts the 5-parameter linear map exactly.
  const Eigen::MatrixXd jplus = pseudoInverse(finiteDifferenceJacobian(f, origin));
  const Eigen::MatrixXd jtilde = pseudoInverse(A).topRows(2);

  const UniformBoxSampler sampler(Eigen::Vector2d(s.half_range, s.half_range));
  const Eigen::MatrixXd freshTheta = sampler.draw(s.fresh_samples, Rng::deriveSeed(s.seed, 0));
  const Eigen::MatrixXd freshX = featureDifferences(f, origin, f(origin), freshTheta, 1);

  r.N = s.N;
  for (int N : s.N) {
    LearnOptions o;
    o.samples = N;
    o.seed = s.seed;
    o.stream = static_cast<std::uint64_t>(N);  // N >= 1: never the fresh set's stream 0
    o.keep_samples = true;
    o.threads = 1;
    const LearnResult L = learnInverseJacobian(f, origin, sampler, o);
    r.train.push_back(rowFor(jplus, L.J, jtilde, L.dTheta, L.dX));
    r.fresh.push_back(rowFor(jplus, L.J, jtilde, freshTheta, freshX));
    r.rank.push_back(L.diagnostics.rank);
  }
  return r;
}

}  // namespace invjac::paper
