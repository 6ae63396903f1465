#include "invjac/learn/learner.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "invjac/core/interrupt.hpp"
#include "invjac/core/parallel.hpp"
#include "invjac/core/progress.hpp"
#include "invjac/learn/missing_features.hpp"
#include "svd.hpp"

namespace invjac {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// The held-out set is drawn from its own sub-stream of the seed, so it never
// overlaps the learning set.
constexpr std::uint64_t kHeldoutStream = 0xC0FFEE5EED5A17ULL;

double defaultTolerance(Eigen::Index rows, Eigen::Index cols, double sigma_max) {
  return static_cast<double>(std::max(rows, cols)) * kEps * sigma_max;
}

// Spectral filter of the pseudo-inverse with ridge: sigma / (sigma^2 + rho),
// zero below the tolerance (truncation keeps noise directions out of J).
double filter(double sigma, double tol, double ridge) {
  if (sigma <= tol || sigma <= 0) return 0.0;
  return sigma / (sigma * sigma + ridge);
}

// Dense decompositions above this many flops (about 0.1-1 s) run on a
// helper thread so Ctrl-C stops them at once (runInterruptible); smaller
// ones run inline, where a thread would only add cost.
constexpr double kInterruptibleFlops = 2e8;

std::string shape(Eigen::Index r, Eigen::Index c) { return std::to_string(r) + "x" + std::to_string(c); }

ThinSvd interruptibleSvd(const Eigen::MatrixXd& dX) {
  const double flops = static_cast<double>(dX.rows()) * static_cast<double>(dX.cols()) *
                       static_cast<double>(std::min(dX.rows(), dX.cols()));
  if (flops < kInterruptibleFlops) return thinSvd(dX);
  // The helper owns a copy: an interrupted caller unwinds and frees dX.
  auto in = std::make_shared<const Eigen::MatrixXd>(dX);
  auto out = std::make_shared<ThinSvd>();
  runInterruptible([in, out] { *out = thinSvd(*in); }, "the SVD of dX",
                   Progress::enabled() ? "learner: SVD of a " + shape(dX.rows(), dX.cols()) + " matrix, seconds" : "");
  return std::move(*out);
}

// G = dX dXᵀ (or dXᵀ dX), lower triangle, by blocks of samples (or
// features) with an interrupt check between blocks: for thousands of points
// this product alone takes tens of seconds. Scalar: the accumulation's
// precision.
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> gramLower(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& dX, bool features_side) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index k = features_side ? dX.rows() : dX.cols();
  const Eigen::Index n = features_side ? dX.cols() : dX.rows();
  Matrix G = Matrix::Zero(k, k);
  const double flops = static_cast<double>(k) * static_cast<double>(k) * static_cast<double>(n);
  if (flops < kInterruptibleFlops) {
    if (features_side) G.template selfadjointView<Eigen::Lower>().rankUpdate(dX);
    else G.template selfadjointView<Eigen::Lower>().rankUpdate(dX.transpose());
    return G;
  }
  constexpr Eigen::Index kBlock = 256;
  Progress bar("learner: Gram matrix " + shape(k, k) + " over " + std::to_string(n), static_cast<std::size_t>(n),
               Progress::enabled());
  for (Eigen::Index b = 0; b < n; b += kBlock) {
    if (interrupted()) throw Interrupted("interrupted while forming the Gram matrix");
    const Eigen::Index w = std::min(kBlock, n - b);
    if (features_side) G.template selfadjointView<Eigen::Lower>().rankUpdate(dX.middleCols(b, w));
    else G.template selfadjointView<Eigen::Lower>().rankUpdate(dX.middleRows(b, w).transpose());
    bar.tick(static_cast<std::size_t>(w));
  }
  bar.finish();
  return G;
}

Eigen::MatrixXd solveSvd(const Eigen::MatrixXd& dTheta, const Eigen::MatrixXd& dX, double ridge, double tol_in,
                         LearnDiagnostics& d) {
  const ThinSvd svd = interruptibleSvd(dX);
  const Eigen::VectorXd& s = svd.s;
  const double smax = s.size() ? s[0] : 0.0;
  const double tol = tol_in >= 0 ? tol_in : defaultTolerance(dX.rows(), dX.cols(), smax);
  Eigen::VectorXd f(s.size());
  int rank = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    f[i] = filter(s[i], tol, ridge);
    if (s[i] > tol) ++rank;
  }
  d.singular_values = s;
  d.rank = rank;
  d.rank_tolerance = tol;
  // J = dTheta V diag(f) Uᵀ
  return ((dTheta * svd.V) * f.asDiagonal()) * svd.U.transpose();
}

Eigen::MatrixXd solveGram(const Eigen::MatrixXd& dTheta, const Eigen::MatrixXd& dX, double ridge, double tol_in,
                          LearnDiagnostics& d) {
  const Eigen::Index m = dX.rows(), N = dX.cols();
  // Decompose the smaller Gram matrix; both give dX⁺ = dXᵀ (dX dXᵀ)⁺ = (dXᵀ dX)⁺ dXᵀ.
  const bool features_side = m <= N;
  // The solver reads the lower triangle only.
  auto G = std::make_shared<Eigen::MatrixXd>(gramLower<double>(dX, features_side));
  const Eigen::Index k = G->rows();
  auto solved = std::make_shared<Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>>();
  const auto decompose = [G, solved] { solved->compute(*G); };
  if (static_cast<double>(k) * static_cast<double>(k) * static_cast<double>(k) < kInterruptibleFlops)
    decompose();
  else
    runInterruptible(decompose, "the eigen-decomposition of the Gram matrix",
                     Progress::enabled() ? "learner: eigen-decomposition " + shape(k, k) + ", seconds" : "");
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>& eig = *solved;
  if (eig.info() != Eigen::Success) throw std::runtime_error("learner: eigen-decomposition of dX dXᵀ failed");
  // Eigenvalues ascending -> singular values descending.
  Eigen::VectorXd s(k);
  for (Eigen::Index i = 0; i < k; ++i) s[i] = std::sqrt(std::max(0.0, eig.eigenvalues()[k - 1 - i]));
  const double smax = k ? s[0] : 0.0;
  // Squaring loses half the digits: never trust singular values below sqrt(eps) sigma_max.
  const double tol = tol_in >= 0 ? tol_in
                                 : std::max(defaultTolerance(m, N, smax),
                                            std::sqrt(static_cast<double>(std::max(m, N)) * kEps) * smax);
  Eigen::VectorXd w(k);  // 1 / (sigma^2 + rho) on the eigenbasis, ascending order as the solver's
  int rank = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    const double sigma = s[k - 1 - i];
    const bool kept = sigma > tol && sigma > 0;
    w[i] = kept ? 1.0 / (sigma * sigma + ridge) : 0.0;
    if (kept) ++rank;
  }
  d.singular_values = s.head(std::min(m, N));
  d.rank = rank;
  d.rank_tolerance = tol;
  const Eigen::MatrixXd& Q = eig.eigenvectors();
  if (features_side) {
    const Eigen::MatrixXd A = dTheta * dX.transpose();  // n x m
    return ((A * Q) * w.asDiagonal()) * Q.transpose();
  }
  return (((dTheta * Q) * w.asDiagonal()) * Q.transpose()) * dX.transpose();
}

// Numerical rank of the PSD Gram matrix G (lower triangle) from the pivots
// of its pivoted LDLT: pivots above max(m, N) * eps * the largest (eps of the
// precision G was accumulated in; a given tolerance on the singular values
// is squared). Rank-revealing in practice, at a tenth of the eigenvalues' cost.
int pivotedRank(const Eigen::MatrixXd& G, Eigen::Index other_side, double eps, double tol_in, double* tol_out) {
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(G);
  const Eigen::VectorXd& d = ldlt.vectorD();
  const double dmax = d.size() ? std::max(0.0, d.maxCoeff()) : 0.0;
  const double tol = tol_in >= 0 ? tol_in * tol_in
                                 : static_cast<double>(std::max(G.rows(), other_side)) * eps * dmax;
  int rank = 0;
  for (Eigen::Index i = 0; i < d.size(); ++i)
    if (d[i] > tol && d[i] > 0) ++rank;
  *tol_out = std::sqrt(tol);
  return rank;
}

Eigen::MatrixXd solveNormal(const Eigen::MatrixXd& dTheta, const Eigen::MatrixXd& dX, double ridge, double tol_in,
                            bool single, LearnDiagnostics& d, bool* ok, Eigen::MatrixXd* precision) {
  const Eigen::Index m = dX.rows(), N = dX.cols();
  const bool features_side = m <= N;
  const Eigen::Index k = features_side ? m : N;
  // G = dX dXᵀ (or dXᵀ dX) and the right-hand side, in the precision asked
  // for; lower triangles only (both factorisations read no more).
  Eigen::MatrixXd G(k, k);
  Eigen::MatrixXd B;  // features side: B = dTheta dXᵀ (n x m); samples side: dTheta (n x N)
  // (By blocks with interrupt checks when large, as for the Gram solver;
  // the factorisations below are not interruptible.)
  if (single) {
    const Eigen::MatrixXf X = dX.cast<float>();
    G = gramLower<float>(X, features_side).cast<double>();
    B = features_side ? Eigen::MatrixXd((dTheta.cast<float>() * X.transpose()).cast<double>()) : dTheta;
  } else {
    G = gramLower<double>(dX, features_side);
    B = features_side ? Eigen::MatrixXd(dTheta * dX.transpose()) : dTheta;
  }
  // Single-precision accumulation adds rounding of about ε_f √N of the
  // diagonal to every entry: a tenfold margin keeps it out of the rank.
  const double eps = single ? 10.0 * static_cast<double>(std::numeric_limits<float>::epsilon()) : kEps;
  double tol = 0;
  const int rank = pivotedRank(G, features_side ? N : m, eps, tol_in, &tol);
  G.diagonal().array() += ridge;
  // In place: these matrices are megabytes, and fresh pages cost.
  const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(G);
  *ok = llt.info() == Eigen::Success;
  if (!*ok) return {};
  d.singular_values.resize(0);
  d.rank = rank;
  d.rank_tolerance = tol;
  if (features_side && precision) {
    // P = G⁻¹ is wanted anyway (missing features): J = B P from it.
    precision->setIdentity(k, k);
    llt.solveInPlace(*precision);
    return B * *precision;
  }
  // J = B G⁻¹ (features side) or dTheta G⁻¹ dXᵀ (samples side); G is symmetric.
  const Eigen::MatrixXd BGinv = llt.solve(B.transpose()).transpose();
  return features_side ? BGinv : Eigen::MatrixXd(BGinv * dX.transpose());
}

// J dX - dTheta, row by row: the RMS training residual and the share of
// each parameter's variance J explains.
void trainingFit(const Eigen::MatrixXd& J, const Eigen::MatrixXd& dTheta, const Eigen::MatrixXd& dX,
                 LearnDiagnostics& d) {
  const Eigen::VectorXd sq = (J * dX - dTheta).rowwise().squaredNorm();
  d.train_residual = std::sqrt(sq.sum() / static_cast<double>(dX.cols()));
  d.explained = Eigen::VectorXd::Ones(J.rows()) - sq.cwiseQuotient(dTheta.rowwise().squaredNorm());
}

void checkFinite(const Eigen::MatrixXd& M, const char* what) {
  if (!M.allFinite()) throw std::invalid_argument(std::string("learner: ") + what + " contains NaN or Inf");
}

}  // namespace

double LearnDiagnostics::condition_number() const {
  if (rank <= 0 || singular_values.size() == 0) return std::numeric_limits<double>::infinity();
  return singular_values[0] / singular_values[rank - 1];
}

double predictionResidual(const Eigen::MatrixXd& J, const Eigen::MatrixXd& dTheta, const Eigen::MatrixXd& dX) {
  if (dX.cols() == 0) return 0.0;
  const Eigen::MatrixXd r = J * dX - dTheta;
  return std::sqrt(r.squaredNorm() / static_cast<double>(dX.cols()));
}

Eigen::MatrixXd solveInverseJacobian(const Eigen::MatrixXd& dTheta, const Eigen::MatrixXd& dX, double ridge,
                                     double rank_tolerance, LearnSolver solver, LearnDiagnostics* diag,
                                     Eigen::MatrixXd* precision) {
  if (dX.cols() < 1) throw std::invalid_argument("learner: need at least one sample (N >= 1)");
  if (dTheta.cols() != dX.cols())
    throw std::invalid_argument("learner: dTheta has " + std::to_string(dTheta.cols()) + " samples but dX has " +
                                std::to_string(dX.cols()));
  if (dTheta.rows() < 1 || dX.rows() < 1) throw std::invalid_argument("learner: empty parameter or feature vectors");
  if (!std::isfinite(ridge) || ridge < 0)
    throw std::invalid_argument("learner: ridge must be finite and non-negative, got " + std::to_string(ridge));
  if (std::isnan(rank_tolerance)) throw std::invalid_argument("learner: rank tolerance is NaN");
  checkFinite(dTheta, "dTheta");
  checkFinite(dX, "dX");

  LearnDiagnostics local;
  LearnDiagnostics& d = diag ? *diag : local;
  Eigen::MatrixXd J;
  bool factored = false;
  // Without a ridge a rank-deficient dX could pass the factorisation with a
  // tiny pivot: the spectral solvers truncate instead.
  const bool single = solver == LearnSolver::NormalEquationsFloat;
  if (precision) precision->resize(0, 0);
  if ((solver == LearnSolver::NormalEquations || single) && ridge > 0)
    J = solveNormal(dTheta, dX, ridge, rank_tolerance, single, d, &factored, precision);
  if (!factored)
    J = solver == LearnSolver::SVD ? solveSvd(dTheta, dX, ridge, rank_tolerance, d)
                                   : solveGram(dTheta, dX, ridge, rank_tolerance, d);
  // Finite input and a filtered spectrum cannot produce NaN; guard anyway so
  // no caller ever receives one (e.g. overflow from absurd magnitudes).
  if (!J.allFinite()) throw std::runtime_error("learner: solution overflowed (features or perturbations too large)");
  if (precision && ridge > 0 && precision->size() == 0) *precision = ridgePrecision(dX, ridge);
  trainingFit(J, dTheta, dX, d);
  d.ridge = ridge;
  return J;
}

Eigen::MatrixXd featureDifferences(const VectorFunction& f, const Eigen::VectorXd& theta0, const Eigen::VectorXd& x0,
                                   const Eigen::MatrixXd& dTheta, int threads, bool progress,
                                   const std::string& label) {
  if (dTheta.rows() != theta0.size())
    throw std::invalid_argument("learner: perturbations have dimension " + std::to_string(dTheta.rows()) +
                                " but theta0 has " + std::to_string(theta0.size()));
  const Eigen::Index m = x0.size(), N = dTheta.cols();
  Eigen::MatrixXd dX(m, N);
  Progress bar(label, static_cast<std::size_t>(N), progress);
  parallelFor(
      static_cast<std::size_t>(N),
      [&](std::size_t k) {
        const Eigen::Index c = static_cast<Eigen::Index>(k);
        const Eigen::VectorXd x = f(theta0 + dTheta.col(c));
        if (x.size() != m)
          throw std::invalid_argument("learner: f returned " + std::to_string(x.size()) + " features for sample " +
                                      std::to_string(k) + ", expected " + std::to_string(m));
        if (!x.allFinite())
          throw std::invalid_argument("learner: f returned NaN or Inf for sample " + std::to_string(k));
        dX.col(c) = x - x0;
        bar.tick();
      },
      threads);
  bar.finish();
  return dX;
}

LearnResult learnInverseJacobian(const VectorFunction& f, const Eigen::VectorXd& theta0,
                                 const PerturbationSampler& sampler, const LearnOptions& o) {
  if (!f) throw std::invalid_argument("learner: no function given");
  if (theta0.size() == 0) throw std::invalid_argument("learner: theta0 is empty");
  if (!theta0.allFinite()) throw std::invalid_argument("learner: theta0 contains NaN or Inf");
  if (o.samples < 1) throw std::invalid_argument("learner: need N >= 1 samples, got " + std::to_string(o.samples));
  if (o.heldout_samples < 0) throw std::invalid_argument("learner: held-out sample count must be >= 0");
  if (!std::isfinite(o.relative_ridge) || o.relative_ridge < 0)
    throw std::invalid_argument("learner: relative ridge must be finite and non-negative, got " +
                                std::to_string(o.relative_ridge));
  if (sampler.dimension() != theta0.size())
    throw std::invalid_argument("learner: sampler has dimension " + std::to_string(sampler.dimension()) +
                                " but theta0 has " + std::to_string(theta0.size()));

  LearnResult r;
  r.x0 = f(theta0);
  if (r.x0.size() == 0) throw std::invalid_argument("learner: f returned no features");
  if (!r.x0.allFinite()) throw std::invalid_argument("learner: f(theta0) contains NaN or Inf");

  const std::uint64_t seed = o.drawSeed();
  Eigen::MatrixXd dTheta = sampler.draw(o.samples, seed);
  Eigen::MatrixXd dX = featureDifferences(f, theta0, r.x0, dTheta, o.threads, o.progress, o.label);
  const double ridge = o.ridge + o.relative_ridge * dX.squaredNorm() / static_cast<double>(dX.rows());
  r.J = solveInverseJacobian(dTheta, dX, ridge, o.rank_tolerance, o.solver, &r.diagnostics,
                             o.keep_precision ? &r.precision : nullptr);

  if (o.heldout_samples > 0) {
    const Eigen::MatrixXd hTheta = sampler.draw(o.heldout_samples, Rng::deriveSeed(seed, kHeldoutStream));
    const Eigen::MatrixXd hX = featureDifferences(f, theta0, r.x0, hTheta, o.threads, false, o.label);
    r.diagnostics.heldout_residual = predictionResidual(r.J, hTheta, hX);
  }
  if (o.keep_samples) {
    r.dTheta = std::move(dTheta);
    r.dX = std::move(dX);
  }
  return r;
}

}  // namespace invjac
