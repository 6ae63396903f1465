#include "invjac/core/statistics.hpp"

#include <cmath>

namespace invjac {

float upperMedianOfNonNegative(std::vector<float>& values, std::vector<float>& scratch) {
  const std::size_t n = values.size();
  double total = 0;
  for (const float v : values) total += static_cast<double>(v);
  const double mean = total / static_cast<double>(n);
  if (n < 64 || !(mean > 0) || !std::isfinite(mean)) return upperMedianInPlace(values);
  // Bins over [0, 4 mean) (the median of non-negative values is below
  // twice their mean); larger values share the last bin. Binning is
  // monotone, so the value of rank n / 2 lies in the bin where the counts
  // pass it, and nth_element sorts out that bin alone.
  constexpr int kBins = 128;
  const float scale = static_cast<float>(kBins / (4.0 * mean));
  const auto bin = [scale](float v) { return std::min(kBins - 1, static_cast<int>(v * scale)); };
  int counts[kBins] = {};
  for (const float v : values) ++counts[bin(v)];
  const int k = static_cast<int>(n / 2);
  int b = 0, below = 0;
  while (below + counts[b] <= k) below += counts[b++];
  scratch.clear();
  for (const float v : values)
    if (bin(v) == b) scratch.push_back(v);
  const auto nth = scratch.begin() + (k - below);
  std::nth_element(scratch.begin(), nth, scratch.end());
  return *nth;
}

}  // namespace invjac
