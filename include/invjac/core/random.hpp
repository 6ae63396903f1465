#pragma once
// Deterministic random numbers owned by invjac.
//
// std::uniform_real_distribution and std::normal_distribution differ between
// standard libraries, so datasets and learned models would not regenerate
// identically elsewhere. Rng fixes the bit stream (xoshiro256**, seeded by
// SplitMix64) and the transforms (53-bit uniform, Box-Muller normal).
#include <cstdint>

namespace invjac {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1);

  // An independent generator for sub-stream `stream` of this seed; used to give
  // each sample or frame its own stream so results never depend on threading.
  static Rng stream(std::uint64_t seed, std::uint64_t stream);
  // The seed of sub-stream `stream` of `seed`, for work that itself draws
  // many streams (a cascade level's samples, a study level's trials): the
  // one way invjac derives a seed from another.
  static std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t stream);

  std::uint64_t next();
  double uniform();                       // [0, 1)
  double uniform(double lo, double hi);   // [lo, hi)
  double normal();                        // N(0, 1)
  double normal(double mean, double sigma);
  int uniformInt(int lo, int hi);         // [lo, hi] inclusive

 private:
  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace invjac
