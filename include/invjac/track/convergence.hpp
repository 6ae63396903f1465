#pragma once
// Baker & Matthews' convergence frequency of a single-frame alignment: the
// 4 corners of a known template are perturbed by Gaussian noise of sigma px
// (each coordinate), the method aligns from there on the unperturbed frame,
// and a trial converges when it ends within success_px (corner RMS) of the
// truth. Every method gets the same starts: trial k at sigma is a function
// of (seed, sigma, k) alone, whatever the thread count.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "invjac/geometry/corners.hpp"
#include "invjac/track/frame_tracker.hpp"

namespace invjac {

struct ConvergenceOptions {
  std::vector<double> sigmas_px = {2, 5, 10, 15, 20, 25, 30, 35, 40};
  int trials = 100;
  std::uint64_t seed = 1;
  double success_px = 1.0;
  // Trials side by side: the alignment is then called from several threads at once.
  bool parallel = true;

  void validate() const;  // throws std::invalid_argument naming the bad field
};

// One alignment from `start`: the corners it reaches, its iterations in
// *iterations. Throws when the method gives up (the trial fails).
using CornerAlignment = std::function<Corners(const Corners& start, int* iterations)>;

// The alignment of a tracker placed on `frame` (both must outlive it): a
// HyperplaneTracker's align() (cascade and final alignment) or a
// TemplateBaseline's. Throws std::invalid_argument for another kind.
CornerAlignment alignmentOf(const FrameTracker& tracker, const cv::Mat& frame);

// The start of `trial` at `sigma_px`; nullopt when the draw folds the
// quadrilateral (no method can align from there: the trial fails).
std::optional<Corners> convergenceStart(const Corners& truth, double sigma_px, std::uint64_t seed, int trial);

struct ConvergencePoint {
  double sigma_px = 0;
  int trials = 0, successes = 0;
  int gave_up = 0;  // alignments that threw
  double ms_mean = 0, iterations_mean = 0;
  double rate() const { return trials > 0 ? static_cast<double>(successes) / trials : 0.0; }
};

struct ConvergenceHooks {
  std::function<void()> tick;  // after every trial (from the trials' threads)
  // After every trial, with whether it converged (serial runs only: a
  // method whose state a diverged alignment spoils can rebuild it here).
  std::function<void(bool converged)> after_trial;
};

// One point per sigma, in order.
std::vector<ConvergencePoint> convergenceStudy(const Corners& truth, const CornerAlignment& align,
                                               const ConvergenceOptions& options, const ConvergenceHooks& hooks = {});

}  // namespace invjac
