#pragma once
// The generic J⊕ learner (Lapresté, Jurie, Dhome, Chaumette, ICRA 2004;
// the hyperplane approximation of Jurie & Dhome, PAMI 2002).
//
// Around a reference theta0, draw N perturbations dTheta (n x N), measure
// dX = f(theta0 + dTheta) - f(theta0) (m x N) and solve J dX = dTheta in least
// squares: J⊕ = dTheta dX⁺ (n x m). Online, the parameter correction for a
// feature difference dx is one matrix-vector product J⊕ dx.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "invjac/learn/sampler.hpp"

namespace invjac {

// f: R^n -> R^m. Must be safe to call concurrently from several threads
// (learning evaluates perturbations in parallel); set threads = 1 otherwise.
using VectorFunction = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

enum class LearnSolver {
  // Thin SVD of dX (Eigen's BDCSVD): the most accurate, gives the singular
  // values directly. Default.
  SVD,
  // Eigen-decomposition of the Gram matrix dX dXᵀ (m x m): much faster when
  // N >> m, but squares the condition number; use with a ridge term.
  Gram,
  // Cholesky factorisation of the ridge-regularised normal equations
  // (dX dXᵀ + rho I) (the smaller side): no spectrum, the fastest. Needs a
  // ridge: with rho = 0, or if the factorisation fails, it is Gram.
  // Diagnostics then have no singular values; the rank is estimated from
  // the pivots of a pivoted LDLT of the unregularised Gram matrix (pivots
  // above max(m, N) * eps * the largest one; eps is the double epsilon, or
  // 10 x the float one for the single-precision accumulation, whose
  // rounding grows with N): a tenth of the cost of its eigenvalues.
  NormalEquations,
  // The same with dX dXᵀ and dTheta dXᵀ accumulated in single precision (the
  // factorisation stays in double): half the time of the products, accurate
  // enough when the ridge bounds the condition number (measured by
  // invjac-learn-servo against the SVD).
  NormalEquationsFloat,
};

struct LearnOptions {
  int samples = 100;            // N, number of learning perturbations
  int heldout_samples = 0;      // fresh perturbations for the held-out residual (0: none)
  // Tikhonov term rho: J = dTheta dXᵀ (dX dXᵀ + rho I)⁻¹, with
  // rho = ridge + relative_ridge * |dX|²_F / m: the relative part scales
  // with the mean squared feature difference per feature, so one setting
  // suits features of any magnitude (gray levels, normalised intensities).
  double ridge = 0.0;
  double relative_ridge = 0.0;
  // Singular values of dX below rank_tolerance are treated as zero. Negative:
  // the default max(m, N) * eps * sigma_max (as in numpy.linalg.matrix_rank).
  double rank_tolerance = -1.0;
  LearnSolver solver = LearnSolver::SVD;
  std::uint64_t seed = 1;       // fixes dTheta (and the held-out set) whatever the thread count
  // Draw from sub-stream `stream` of seed (Rng::deriveSeed), e.g. one per
  // cascade level, instead of from seed itself.
  std::optional<std::uint64_t> stream;
  int threads = 0;              // 0: all hardware threads
  bool progress = false;        // progress on stderr
  std::string label = "learning J⊕";
  bool keep_samples = false;    // keep dTheta and dX in the result
  // Also return the precision matrix P = (dX dXᵀ + rho I)⁻¹ (m x m, the
  // missing-feature imputer's, learn/missing_features.hpp) when rho > 0.
  // The normal-equation solvers take it from the factorisation they solve
  // with (J = dTheta dXᵀ P), so the Gram matrix is formed once.
  bool keep_precision = false;

  // The seed the perturbations are drawn with (seed, or its sub-stream).
  std::uint64_t drawSeed() const { return stream ? Rng::deriveSeed(seed, *stream) : seed; }
};

struct LearnDiagnostics {
  Eigen::VectorXd singular_values;  // of dX, descending
  int rank = 0;                     // numerical rank of dX
  double rank_tolerance = 0;        // the tolerance used for rank and truncation
  double ridge = 0;                 // the Tikhonov term rho used (absolute)
  double train_residual = 0;        // RMS over samples of |J dx - dtheta| on the learning set
  double heldout_residual = -1;     // same on held-out perturbations (-1: not computed)
  // Per parameter, the share of its variance on the learning set that J
  // predicts: 1 - |(J dX - dTheta) row i|² / |dTheta row i|² (observability).
  Eigen::VectorXd explained;
  double condition_number() const;  // sigma_max / sigma_rank (inf when rank is 0)
};

struct LearnResult {
  Eigen::MatrixXd J;  // J⊕, n x m
  LearnDiagnostics diagnostics;
  Eigen::MatrixXd dTheta, dX;  // filled when keep_samples
  Eigen::MatrixXd precision;   // filled when keep_precision and the ridge is > 0
  Eigen::VectorXd x0;          // f(theta0)
};

// Learns J⊕ of f around theta0 from sampler's perturbations: the one entry
// point every J⊕ of invjac (tracker levels, servo stages, the paper's
// examples) is learned through.
// Throws std::invalid_argument for N < 1, a sampler of the wrong dimension,
// an empty theta0, a negative or non-finite ridge, or f returning
// non-finite values or sizes that vary.
LearnResult learnInverseJacobian(const VectorFunction& f, const Eigen::VectorXd& theta0,
                                 const PerturbationSampler& sampler, const LearnOptions& options = {});

// dX = f(theta0 + dTheta.col(k)) - x0 for every k, in parallel. Throws on
// non-finite values or inconsistent output sizes.
Eigen::MatrixXd featureDifferences(const VectorFunction& f, const Eigen::VectorXd& theta0, const Eigen::VectorXd& x0,
                                   const Eigen::MatrixXd& dTheta, int threads = 0, bool progress = false,
                                   const std::string& label = "learning J⊕");

// Solves J dX = dTheta in least squares (the core of the learner), with
// truncation below the rank tolerance and an optional ridge. Fills diag
// (singular values, rank, training residual, explained shares) when given,
// and *precision with (dX dXᵀ + ridge I)⁻¹ when given and ridge > 0 (else
// empties it). Never returns NaN or Inf for finite input.
Eigen::MatrixXd solveInverseJacobian(const Eigen::MatrixXd& dTheta, const Eigen::MatrixXd& dX, double ridge = 0.0,
                                     double rank_tolerance = -1.0, LearnSolver solver = LearnSolver::SVD,
                                     LearnDiagnostics* diag = nullptr, Eigen::MatrixXd* precision = nullptr);

// RMS over columns of |J dX - dTheta|.
double predictionResidual(const Eigen::MatrixXd& J, const Eigen::MatrixXd& dTheta, const Eigen::MatrixXd& dX);

}  // namespace invjac
