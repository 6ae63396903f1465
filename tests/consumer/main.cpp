// A consumer of an installed invjac: learns the inverse of a linear map.
#include <invjac/learn/learner.hpp>

#include <cstdio>

int main() {
  Eigen::Matrix2d A;
  A << 2, 1, -1, 3;
  auto f = [&](const Eigen::VectorXd& th) -> Eigen::VectorXd { return A * th; };
  invjac::LearnOptions opt;
  opt.samples = 20;
  const auto r = invjac::learnInverseJacobian(f, Eigen::Vector2d::Zero(), invjac::UniformBoxSampler(Eigen::Vector2d(1, 1)), opt);
  const double err = (r.J * A - Eigen::Matrix2d::Identity()).norm();
  std::printf("consumer: |J A - I| = %.3g\n", err);
  return err < 1e-9 ? 0 : 1;
}
