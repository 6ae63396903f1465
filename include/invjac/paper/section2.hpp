#pragma once
// The two numerical examples of Section II of Lapresté, Jurie, Dhome and
// Chaumette (ICRA 2004), as reusable experiments (invjac-paper prints them,
// the tests assert their claims).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace invjac::paper {

// ---- Quadratic example -----------------------------------------------------
// f: R^2 -> R^p, x_i = a_i1 t1 + a_i2 t2 + a_i3 t1 t2 + a_i4 t1^2 + a_i5 t2^2,
// a_ij uniform in [-1, 1] (seeded), interest point the origin, perturbations
// uniform in [-h, h]^2.
struct QuadraticOptions {
  int features = 10;              // p
  double half_range = 1.0;        // h
  int fresh_samples = 1000;       // size of the fresh (held-out) set
  std::vector<int> N = {1, 2, 3, 4, 5, 10, 50, 100, 500};
  std::uint64_t seed = 2004;
};

// Mean over samples of |C dx - dtheta| for the three inverses C.
struct ResidualRow {
  double jplus = 0;   // J_f⁺: pseudo-inverse of the Jacobian at the origin
  double joplus = 0;  // J_f⊕ learned from the N samples
  double jtilde = 0;  // J̃_f⁺: first two rows of the pseudo-inverse of the 5-parameter linear map
};

struct QuadraticResult {
  Eigen::MatrixXd A;               // p x 5 coefficients
  std::vector<int> N;
  std::vector<ResidualRow> train;  // on the perturbations used for learning
  std::vector<ResidualRow> fresh;  // on fresh perturbations
  std::vector<int> rank;           // numerical rank of dX per N
};

QuadraticResult runQuadratic(const QuadraticOptions& setup = {});

// ---- Rosenbrock example ----------------------------------------------------
// r(u, v) = (u - 1)^2 + 10 (u^2 - v)^2, minimum at (1, 1). The online function
// is r translated by an unknown s = (u0, v0): r_s(w) = r(w - s), minimum at
// (1, 1) + s. Features: the values of the function at p probe points around
// the current estimate, x(w) = [r_s(w + q_j)]_j. J⊕ is learned around the
// untranslated minimum from `perturbations` random offsets, turning the scalar
// minimisation into seeking the reference feature values; one step
// w' = w - J⊕ (x(w) - x*) then lands on the translated minimum.
struct RosenbrockOptions {
  int probes = 10;                 // p probe points, uniform in [-1, 1]^2
  int perturbations = 10;          // q learning perturbations, uniform in [-1, 1]^2
  Eigen::Vector2d shift{0.5, 0.0}; // s = (u0, v0), unknown to the method
  std::vector<Eigen::Vector2d> starts = {{-1.2, 1.0}, {0.0, 0.0}, {2.0, 2.0}, {-0.5, 2.5}, {1.0, -1.0}, {3.0, 4.0}};
  std::uint64_t seed = 2004;
};

struct RosenbrockStart {
  Eigen::Vector2d start;
  double joplus_error = 0;         // |w' - minimum| after ONE J⊕ step
  int lm_iterations = 0;           // Ceres Levenberg-Marquardt iterations to convergence
  double lm_final_error = 0;       // |w_LM - minimum|
  bool lm_converged = false;
};

struct RosenbrockResult {
  Eigen::Vector2d minimum;         // the translated minimum, (1, 1) + s
  int rank = 0;                    // numerical rank of dX
  Eigen::VectorXd singular_values;
  std::vector<RosenbrockStart> starts;
};

RosenbrockResult runRosenbrock(const RosenbrockOptions& setup = {});

// One J⊕ step error (max over starts) for a grid of probe / perturbation
// counts: shows that p < 5 or q < 5 is not enough.
struct RosenbrockCountRow {
  int probes, perturbations, rank;
  double max_error;
};
std::vector<RosenbrockCountRow> rosenbrockCountStudy(const std::vector<int>& counts, const RosenbrockOptions& base = {});

}  // namespace invjac::paper
