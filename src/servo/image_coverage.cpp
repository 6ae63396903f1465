#include "invjac/servo/image_coverage.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace invjac {

double imageCoverage(const PinholeCamera& camera, const Corners& corners) {
  // Sutherland-Hodgman: clip the quadrilateral against the image's four edges.
  std::vector<Eigen::Vector2d> poly(corners.begin(), corners.end());
  const double lo_x = -0.5, lo_y = -0.5, hi_x = camera.width - 0.5, hi_y = camera.height - 0.5;
  for (int edge = 0; edge < 4 && !poly.empty(); ++edge) {
    auto inside = [&](const Eigen::Vector2d& p) {
      switch (edge) {
        case 0: return p.x() >= lo_x;
        case 1: return p.x() <= hi_x;
        case 2: return p.y() >= lo_y;
        default: return p.y() <= hi_y;
      }
    };
    auto cut = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      const double t = edge == 0   ? (lo_x - a.x()) / (b.x() - a.x())
                       : edge == 1 ? (hi_x - a.x()) / (b.x() - a.x())
                       : edge == 2 ? (lo_y - a.y()) / (b.y() - a.y())
                                   : (hi_y - a.y()) / (b.y() - a.y());
      return Eigen::Vector2d(a + t * (b - a));
    };
    std::vector<Eigen::Vector2d> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d& a = poly[i];
      const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
      if (inside(b)) {
        if (!inside(a)) out.push_back(cut(a, b));
        out.push_back(b);
      } else if (inside(a)) {
        out.push_back(cut(a, b));
      }
    }
    poly = std::move(out);
  }
  double area = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
    area += a.x() * b.y() - a.y() * b.x();
  }
  const double share = 0.5 * std::abs(area) / (static_cast<double>(camera.width) * camera.height);
  return std::isfinite(share) ? std::min(share, 1.0) : 0.0;
}

}  // namespace invjac
