// Learner cost for tracker-sized problems: m features, N = 4m samples, 8 parameters.
#include <benchmark/benchmark.h>

#include "invjac/core/random.hpp"
#include "invjac/learn/learner.hpp"

namespace {

void solve(benchmark::State& state, invjac::LearnSolver solver) {
  const int m = static_cast<int>(state.range(0));
  const int N = 4 * m, n = 8;
  invjac::Rng rng(1);
  Eigen::MatrixXd dX(m, N), dTheta(n, N);
  for (int j = 0; j < N; ++j) {
    for (int i = 0; i < m; ++i) dX(i, j) = rng.normal();
    for (int i = 0; i < n; ++i) dTheta(i, j) = rng.normal();
  }
  for (auto _ : state) {
    auto J = invjac::solveInverseJacobian(dTheta, dX, 1e-3, -1, solver);
    benchmark::DoNotOptimize(J.data());
  }
  state.SetLabel("N = 4m, n = 8");
}

void BM_SolveSvd(benchmark::State& s) { solve(s, invjac::LearnSolver::SVD); }
void BM_SolveGram(benchmark::State& s) { solve(s, invjac::LearnSolver::Gram); }

void BM_Predict(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  Eigen::MatrixXd J = Eigen::MatrixXd::Random(8, m);
  Eigen::VectorXd dx = Eigen::VectorXd::Random(m), dtheta(8);
  for (auto _ : state) {
    dtheta.noalias() = J * dx;
    benchmark::DoNotOptimize(dtheta.data());
  }
}

}  // namespace

BENCHMARK(BM_SolveSvd)->Arg(100)->Arg(400)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolveGram)->Arg(100)->Arg(400)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Predict)->Arg(400)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
