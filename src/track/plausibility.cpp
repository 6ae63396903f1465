#include "invjac/track/plausibility.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>

namespace invjac {

QuadMotion quadMotion(const Corners& previous, const Corners& current) {
  // Corners as complex numbers: the least-squares similarity z -> s z + t.
  using C = std::complex<double>;
  C a[4], b[4], ca = 0, cb = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    a[i] = C(previous[i].x(), previous[i].y());
    b[i] = C(current[i].x(), current[i].y());
    ca += 0.25 * a[i];
    cb += 0.25 * b[i];
  }
  C num = 0;
  double den = 0, side = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    num += std::conj(a[i] - ca) * (b[i] - cb);
    den += std::norm(a[i] - ca);
    side += 0.25 * std::abs(a[(i + 1) % 4] - a[i]);
  }
  QuadMotion m;
  if (!(den > 0 && side > 0) || !std::isfinite(std::abs(num))) {
    m.distortion = m.log_scale = m.rotation = std::numeric_limits<double>::infinity();
    return m;
  }
  const C s = num / den;
  double worst = 0;
  for (std::size_t i = 0; i < 4; ++i) worst = std::max(worst, std::abs((b[i] - cb) - s * (a[i] - ca)));
  m.distortion = worst / side;
  m.log_scale = std::abs(std::log(std::abs(s)));
  m.rotation = std::abs(std::arg(s));
  if (!std::isfinite(m.distortion)) m.distortion = std::numeric_limits<double>::infinity();
  if (!std::isfinite(m.log_scale)) m.log_scale = std::numeric_limits<double>::infinity();
  return m;
}

std::string implausibleMotion(const MotionBounds& bounds, const Corners& previous, const Corners& current, int frames) {
  const double extra = std::max(1, frames) - 1;
  const double max_d = std::min(bounds.max_distortion_total, bounds.max_distortion + extra * bounds.distortion_growth);
  const double max_s = std::min(bounds.max_log_scale_total, bounds.max_log_scale + extra * bounds.log_scale_growth);
  const double max_r = std::min(bounds.max_rotation_total, bounds.max_rotation + extra * bounds.rotation_growth);
  const QuadMotion m = quadMotion(previous, current);
  std::ostringstream os;
  os.precision(3);
  if (!(m.distortion <= max_d))
    os << "the quadrilateral changed shape by " << m.distortion << " of its side in " << frames
       << " frame(s) (at most " << max_d << ")";
  else if (!(m.log_scale <= max_s))
    os << "the quadrilateral changed size by a factor " << std::exp(m.log_scale) << " in " << frames
       << " frame(s) (at most " << std::exp(max_s) << ")";
  else if (!(m.rotation <= max_r))
    os << "the quadrilateral turned by " << m.rotation * 180 / 3.14159265358979 << " degrees in " << frames
       << " frame(s) (at most " << max_r * 180 / 3.14159265358979 << ")";
  return os.str();
}

}  // namespace invjac
