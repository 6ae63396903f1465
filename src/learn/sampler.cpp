#include "invjac/learn/sampler.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace invjac {
namespace {

void checkScales(const Eigen::VectorXd& s, const char* what) {
  if (s.size() == 0) throw std::invalid_argument(std::string(what) + ": no parameters (empty range vector)");
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (!std::isfinite(s[i]) || s[i] < 0)
      throw std::invalid_argument(std::string(what) + ": parameter " + std::to_string(i) +
                                  " must be finite and non-negative, got " + std::to_string(s[i]));
  if (s.maxCoeff() <= 0) throw std::invalid_argument(std::string(what) + ": all ranges are zero (empty range)");
}

void checkCount(int N) {
  if (N < 1) throw std::invalid_argument("perturbation sampler: need N >= 1 samples, got " + std::to_string(N));
}

// Draws column k from its own stream so the set is a function of (seed, k) only.
template <typename DrawOne>
Eigen::MatrixXd drawColumns(int n, int N, std::uint64_t seed, DrawOne draw_one) {
  checkCount(N);
  Eigen::MatrixXd d(n, N);
  for (int k = 0; k < N; ++k) {
    Rng rng = Rng::stream(seed, static_cast<std::uint64_t>(k));
    d.col(k) = draw_one(rng);
  }
  return d;
}

}  // namespace

UniformBoxSampler::UniformBoxSampler(const Eigen::VectorXd& half_ranges) : h_(half_ranges) {
  checkScales(h_, "UniformBoxSampler");
}

Eigen::MatrixXd UniformBoxSampler::draw(int N, std::uint64_t seed) const {
  return drawColumns(dimension(), N, seed, [&](Rng& rng) {
    Eigen::VectorXd v(h_.size());
    for (Eigen::Index i = 0; i < h_.size(); ++i) v[i] = rng.uniform(-h_[i], h_[i]);
    return v;
  });
}

GaussianSampler::GaussianSampler(const Eigen::VectorXd& sigmas) : s_(sigmas) { checkScales(s_, "GaussianSampler"); }

Eigen::MatrixXd GaussianSampler::draw(int N, std::uint64_t seed) const {
  return drawColumns(dimension(), N, seed, [&](Rng& rng) {
    Eigen::VectorXd v(s_.size());
    for (Eigen::Index i = 0; i < s_.size(); ++i) v[i] = s_[i] * rng.normal();
    return v;
  });
}

GivenPerturbations::GivenPerturbations(const Eigen::MatrixXd& dTheta) : d_(dTheta) {
  if (d_.rows() == 0 || d_.cols() == 0)
    throw std::invalid_argument("GivenPerturbations: the perturbation matrix is empty");
  if (!d_.allFinite()) throw std::invalid_argument("GivenPerturbations: perturbations contain NaN or Inf");
}

Eigen::MatrixXd GivenPerturbations::draw(int N, std::uint64_t) const {
  checkCount(N);
  if (N > d_.cols())
    throw std::invalid_argument("GivenPerturbations: " + std::to_string(N) + " samples requested, only " +
                                std::to_string(d_.cols()) + " given");
  return d_.leftCols(N);
}

FunctionSampler::FunctionSampler(int dimension, std::function<Eigen::VectorXd(Rng&)> draw_one)
    : n_(dimension), draw_one_(std::move(draw_one)) {
  if (n_ < 1) throw std::invalid_argument("FunctionSampler: dimension must be >= 1");
  if (!draw_one_) throw std::invalid_argument("FunctionSampler: no draw function");
}

Eigen::MatrixXd FunctionSampler::draw(int N, std::uint64_t seed) const {
  return drawColumns(n_, N, seed, [&](Rng& rng) {
    Eigen::VectorXd v = draw_one_(rng);
    if (v.size() != n_)
      throw std::invalid_argument("FunctionSampler: draw returned " + std::to_string(v.size()) +
                                  " values, expected " + std::to_string(n_));
    if (!v.allFinite()) throw std::invalid_argument("FunctionSampler: draw returned NaN or Inf");
    return v;
  });
}

}  // namespace invjac
