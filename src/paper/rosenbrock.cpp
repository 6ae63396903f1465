#include <ceres/ceres.h>

#include <cmath>
#include <stdexcept>

#include "invjac/core/random.hpp"
#include "invjac/learn/learner.hpp"
#include "invjac/paper/section2.hpp"

namespace invjac::paper {
namespace {

double rosenbrock(double u, double v) { return (u - 1) * (u - 1) + 10 * (u * u - v) * (u * u - v); }

// The least-squares form of the translated function: r_s = e1^2 + e2^2.
struct TranslatedRosenbrockResiduals {
  Eigen::Vector2d s;
  template <typename T>
  bool operator()(const T* w, T* e) const {
    const T u = w[0] - s.x(), v = w[1] - s.y();
    e[0] = u - T(1);
    e[1] = T(std::sqrt(10.0)) * (u * u - v);
    return true;
  }
};

// Stops LM as soon as the iterate is within `tol` of the known minimum, so
// its count is "iterations to reach the accuracy one J⊕ step reaches".
class StopAtMinimum : public ceres::IterationCallback {
 public:
  StopAtMinimum(const double* w, Eigen::Vector2d minimum, double tol) : w_(w), min_(minimum), tol_(tol) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    if ((Eigen::Vector2d(w_[0], w_[1]) - min_).norm() < tol_) {
      reached_at = it.iteration;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }
  int reached_at = -1;

 private:
  const double* w_;
  Eigen::Vector2d min_;
  double tol_;
};

constexpr double kTolerance = 1e-6;

RosenbrockStart levenbergMarquardt(const Eigen::Vector2d& start, const Eigen::Vector2d& shift,
                                   const Eigen::Vector2d& minimum) {
  double w[2] = {start.x(), start.y()};
  ceres::Problem problem;
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<TranslatedRosenbrockResiduals, 2, 2>(new TranslatedRosenbrockResiduals{shift}),
      nullptr, w);
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = 1000;
  o.function_tolerance = 1e-20;
  o.gradient_tolerance = 1e-20;
  o.parameter_tolerance = 1e-20;
  o.update_state_every_iteration = true;
  StopAtMinimum stop(w, minimum, kTolerance);
  o.callbacks.push_back(&stop);
  o.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  RosenbrockStart r;
  r.start = start;
  r.lm_final_error = (Eigen::Vector2d(w[0], w[1]) - minimum).norm();
  r.lm_converged = stop.reached_at >= 0;
  r.lm_iterations = r.lm_converged ? stop.reached_at : static_cast<int>(summary.iterations.size()) - 1;
  return r;
}

std::vector<Eigen::Vector2d> drawPoints(int count, std::uint64_t seed) {
  std::vector<Eigen::Vector2d> pts;
  Rng rng(seed);
  for (int j = 0; j < count; ++j) {
    const double u = rng.uniform(-1.0, 1.0);
    pts.emplace_back(u, rng.uniform(-1.0, 1.0));
  }
  return pts;
}

struct Learned {
  Eigen::MatrixXd J;
  Eigen::VectorXd x_ref;
  std::vector<Eigen::Vector2d> probes;
  LearnDiagnostics diag;
};

Learned learn(const RosenbrockOptions& s) {
  if (s.probes < 1 || s.perturbations < 1)
    throw std::invalid_argument("Rosenbrock example: need at least one probe and one perturbation");
  Learned L;
  L.probes = drawPoints(s.probes, s.seed);
  const Eigen::Vector2d c(1.0, 1.0);  // the known minimum of the untranslated function
  const auto probes = L.probes;
  const VectorFunction f = [c, probes](const Eigen::VectorXd& d) -> Eigen::VectorXd {
    Eigen::VectorXd x(static_cast<Eigen::Index>(probes.size()));
    for (std::size_t j = 0; j < probes.size(); ++j) {
      const Eigen::Vector2d w = c + d + probes[j];
      x[static_cast<Eigen::Index>(j)] = rosenbrock(w.x(), w.y());
    }
    return x;
  };
  LearnOptions o;
  o.samples = s.perturbations;
  o.seed = s.seed;
  o.stream = 1;  // the probes use the seed itself
  o.threads = 1;
  const LearnResult r = learnInverseJacobian(f, Eigen::VectorXd::Zero(2), UniformBoxSampler(Eigen::Vector2d(1, 1)), o);
  L.J = r.J;
  L.x_ref = r.x0;
  L.diag = r.diagnostics;
  return L;
}

// One J⊕ step from w on the translated function.
Eigen::Vector2d step(const Learned& L, const Eigen::Vector2d& w, const Eigen::Vector2d& shift) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(L.probes.size()));
  for (std::size_t j = 0; j < L.probes.size(); ++j) {
    const Eigen::Vector2d q = w + L.probes[j] - shift;
    x[static_cast<Eigen::Index>(j)] = rosenbrock(q.x(), q.y());
  }
  return w - L.J * (x - L.x_ref);
}

}  // namespace

RosenbrockResult runRosenbrock(const RosenbrockOptions& s) {
  const Learned L = learn(s);
  RosenbrockResult r;
  r.minimum = Eigen::Vector2d(1.0, 1.0) + s.shift;
  r.rank = L.diag.rank;
  r.singular_values = L.diag.singular_values;
  for (const auto& w0 : s.starts) {
    RosenbrockStart st = levenbergMarquardt(w0, s.shift, r.minimum);
    st.joplus_error = (step(L, w0, s.shift) - r.minimum).norm();
    r.starts.push_back(st);
  }
  return r;
}

std::vector<RosenbrockCountRow> rosenbrockCountStudy(const std::vector<int>& counts, const RosenbrockOptions& base) {
  std::vector<RosenbrockCountRow> rows;
  for (int p : counts)
    for (int q : counts) {
      RosenbrockOptions s = base;
      s.probes = p;
      s.perturbations = q;
      const Learned L = learn(s);
      const Eigen::Vector2d minimum = Eigen::Vector2d(1.0, 1.0) + s.shift;
      double worst = 0;
      for (const auto& w0 : s.starts) worst = std::max(worst, (step(L, w0, s.shift) - minimum).norm());
      rows.push_back({p, q, L.diag.rank, worst});
    }
  return rows;
}

}  // namespace invjac::paper
