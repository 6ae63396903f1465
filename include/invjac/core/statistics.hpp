#pragma once
// Medians for robust scales (MAD) and run summaries.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace invjac {

// Standard deviations of normal noise per median absolute deviation.
template <class T>
inline constexpr T kMadToSigma = static_cast<T>(1.4826);

// The value of rank size/2 (for an even count the upper of the two middle
// ones), found in place so that hot loops can reuse a buffer: `values` is
// reordered, nothing is allocated. `values` must not be empty.
template <class T>
T upperMedianInPlace(std::vector<T>& values) {
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

// upperMedianInPlace for values that are all >= 0 (absolute residuals),
// the same value found through a histogram: one pass bins them and only
// the median's bin is ordered, several times faster on hundreds of values
// (robust scales are taken in the trackers' inner loops). `values` may be
// reordered, `scratch` is a reused buffer; `values` must not be empty.
float upperMedianOfNonNegative(std::vector<float>& values, std::vector<float>& scratch);

// The median, the two middle values averaged for an even count (0 when
// empty); reorders `values`.
inline double medianInPlace(std::vector<double>& values) {
  if (values.empty()) return 0.0;
  const double hi = upperMedianInPlace(values);
  if (values.size() % 2) return hi;
  // nth_element leaves the lower half in front: its largest is the other middle value
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  return 0.5 * (hi + *std::max_element(values.begin(), mid));
}

inline double median(std::vector<double> values) { return medianInPlace(values); }

}  // namespace invjac
