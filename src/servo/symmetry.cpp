#include "invjac/servo/symmetry.hpp"

#include <algorithm>
#include <cmath>

#include "invjac/core/angles.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/servo/intensity_features.hpp"

namespace invjac {

RollSymmetry detectRollSymmetry(const PinholeCamera& camera, const PlanarTarget& target, const Pose& cdMo,
                                double threshold) {
  IntensityLayout layout;
  layout.grid = 24;
  layout.disc = true;  // a rolled disc covers the same part of a square target
  layout.blur_sigma_px = 4;
  const IntensityFeatures f(camera, target, cdMo, layout);
  const cv::Mat smoothed = f.smooth(ViewRenderer(camera, target).renderFloat(cdMo));
  const Eigen::VectorXd x0 = f.sample(smoothed);
  const int steps = 72;  // 5°
  std::vector<double> e(steps, 0.0);
  for (int k = 1; k < steps; ++k)
    e[static_cast<std::size_t>(k)] = std::sqrt((f.sample(smoothed, 2 * kPi * k / steps) - x0).squaredNorm() / f.size());
  std::vector<double> sorted(e.begin() + 1, e.end());
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  RollSymmetry s;
  if (!(median > 0)) return s;  // a uniform target: nothing to tell rolls apart, nothing to report here
  for (int k = 4; k <= steps - 4; ++k) {  // at least 20° from the goal
    const double v = e[static_cast<std::size_t>(k)];
    const bool minimum = v <= e[static_cast<std::size_t>(k - 1)] && v <= e[static_cast<std::size_t>((k + 1) % steps)];
    if (minimum && v < threshold * median) {
      s.rolls_deg.push_back(360.0 * k / steps);
      s.residual_ratio.push_back(v / median);
    }
  }
  return s;
}

}  // namespace invjac
