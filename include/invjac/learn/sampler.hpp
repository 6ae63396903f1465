#pragma once
// Perturbation samplers for the learner. Each draw is a pure function of
// (seed, sample index), so the perturbation set never depends on threading.
#include <Eigen/Core>
#include <cstdint>
#include <functional>

#include "invjac/core/random.hpp"

namespace invjac {

class PerturbationSampler {
 public:
  virtual ~PerturbationSampler() = default;
  virtual int dimension() const = 0;
  // n x N matrix of perturbations; throws std::invalid_argument when N < 1.
  virtual Eigen::MatrixXd draw(int N, std::uint64_t seed) const = 0;
};

// Uniform in the box [-h_i, h_i] per parameter. Throws on empty, negative or
// non-finite half-ranges, or when all are zero.
class UniformBoxSampler : public PerturbationSampler {
 public:
  explicit UniformBoxSampler(const Eigen::VectorXd& half_ranges);
  int dimension() const override { return static_cast<int>(h_.size()); }
  Eigen::MatrixXd draw(int N, std::uint64_t seed) const override;

 private:
  Eigen::VectorXd h_;
};

// Independent Gaussians with per-parameter sigma. Same checks as the box.
class GaussianSampler : public PerturbationSampler {
 public:
  explicit GaussianSampler(const Eigen::VectorXd& sigmas);
  int dimension() const override { return static_cast<int>(s_.size()); }
  Eigen::MatrixXd draw(int N, std::uint64_t seed) const override;

 private:
  Eigen::VectorXd s_;
};

// Perturbations given by the caller; draw(N) returns the first N columns and
// throws when fewer are available.
class GivenPerturbations : public PerturbationSampler {
 public:
  explicit GivenPerturbations(const Eigen::MatrixXd& dTheta);
  int dimension() const override { return static_cast<int>(d_.rows()); }
  Eigen::MatrixXd draw(int N, std::uint64_t seed) const override;

 private:
  Eigen::MatrixXd d_;
};

// Any distribution: `draw_one(rng)` draws one perturbation; sample k uses
// Rng::stream(seed, k). Used e.g. for poses uniform in a ball of rotations and
// translations.
class FunctionSampler : public PerturbationSampler {
 public:
  FunctionSampler(int dimension, std::function<Eigen::VectorXd(Rng&)> draw_one);
  int dimension() const override { return n_; }
  Eigen::MatrixXd draw(int N, std::uint64_t seed) const override;

 private:
  int n_;
  std::function<Eigen::VectorXd(Rng&)> draw_one_;
};

}  // namespace invjac
