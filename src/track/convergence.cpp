#include "invjac/track/convergence.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "invjac/core/parallel.hpp"
#include "invjac/core/random.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/track/baselines.hpp"
#include "invjac/track/homography.hpp"
#include "invjac/track/tracker.hpp"

namespace invjac {

void ConvergenceOptions::validate() const {
  if (sigmas_px.empty()) throw std::invalid_argument("ConvergenceOptions::sigmas_px: at least one sigma is needed");
  for (double s : sigmas_px)
    if (!(s > 0 && std::isfinite(s)))
      throw std::invalid_argument("ConvergenceOptions::sigmas_px must be positive and finite, got " + std::to_string(s));
  if (trials < 1) throw std::invalid_argument("ConvergenceOptions::trials must be at least 1, got " + std::to_string(trials));
  if (!(success_px > 0 && std::isfinite(success_px)))
    throw std::invalid_argument("ConvergenceOptions::success_px must be positive and finite");
}

CornerAlignment alignmentOf(const FrameTracker& tracker, const cv::Mat& frame) {
  if (const auto* hyper = dynamic_cast<const HyperplaneTracker*>(&tracker))
    return [hyper, &frame](const Corners& start, int* iterations) {
      const HyperplaneTracker::Alignment a = hyper->align(frame, hyper->warp().fromCorners(start));
      *iterations = a.iterations;
      return hyper->warp().imageCorners(a.state);
    };
  if (const auto* baseline = dynamic_cast<const TemplateBaseline*>(&tracker))
    return [baseline, &frame](const Corners& start, int* iterations) {
      return baseline->corners(baseline->align(frame, baseline->homographyFor(start), iterations));
    };
  throw std::invalid_argument("alignmentOf: " + tracker.method() + " has no single-frame alignment");
}

std::optional<Corners> convergenceStart(const Corners& truth, double sigma_px, std::uint64_t seed, int trial) {
  Rng rng = Rng::stream(Rng::deriveSeed(seed, static_cast<std::uint64_t>(std::lround(sigma_px * 1000))),
                        static_cast<std::uint64_t>(trial));
  Corners start = truth;
  for (auto& p : start) p += Eigen::Vector2d(rng.normal(0, sigma_px), rng.normal(0, sigma_px));
  if (!isValidQuad(start, 25.0)) return std::nullopt;
  return start;
}

std::vector<ConvergencePoint> convergenceStudy(const Corners& truth, const CornerAlignment& align,
                                               const ConvergenceOptions& options, const ConvergenceHooks& hooks) {
  options.validate();
  std::vector<ConvergencePoint> points;
  const auto trials = static_cast<std::size_t>(options.trials);
  for (double sigma : options.sigmas_px) {
    std::vector<char> ok(trials, 0), gave_up(trials, 0);
    std::vector<double> ms(trials, 0.0), iterations(trials, 0.0);
    auto trial = [&](std::size_t k) {
      const std::optional<Corners> start = convergenceStart(truth, sigma, options.seed, static_cast<int>(k));
      if (start) {
        Corners result = *start;
        int its = 0;
        const Stopwatch watch;
        try {
          result = align(*start, &its);
        } catch (const std::exception&) {
          gave_up[k] = 1;
          result = *start;
        }
        ms[k] = watch.ms();
        iterations[k] = its;
        ok[k] = cornerError(result, truth) < options.success_px;
      }
      if (hooks.tick) hooks.tick();
      if (hooks.after_trial) hooks.after_trial(ok[k] != 0);
    };
    if (options.parallel && !hooks.after_trial) {
      parallelFor(trials, trial);
    } else {
      for (std::size_t k = 0; k < trials; ++k) trial(k);
    }
    ConvergencePoint p;
    p.sigma_px = sigma;
    p.trials = options.trials;
    for (std::size_t k = 0; k < trials; ++k) {
      p.successes += ok[k];
      p.gave_up += gave_up[k];
      p.ms_mean += ms[k] / options.trials;
      p.iterations_mean += iterations[k] / options.trials;
    }
    points.push_back(p);
  }
  return points;
}

}  // namespace invjac
