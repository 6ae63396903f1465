#include "invjac/track/homography.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace invjac {

namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Smallest |cross| of the corner triples, relative to the quad's scale: 0 means
// three corners are collinear.
bool hasCollinearTriple(const Corners& q) {
  double scale = 0;
  for (int i = 0; i < 4; ++i) scale = std::max(scale, (q[static_cast<std::size_t>(i)] - q[static_cast<std::size_t>((i + 1) % 4)]).norm());
  if (!(scale > 0)) return true;
  for (int skip = 0; skip < 4; ++skip) {
    Eigen::Vector2d p[3];
    int k = 0;
    for (int i = 0; i < 4; ++i)
      if (i != skip) p[k++] = q[static_cast<std::size_t>(i)];
    if (std::abs(cross(p[1] - p[0], p[2] - p[0])) < 1e-9 * scale * scale) return true;
  }
  return false;
}

}  // namespace

Eigen::Matrix3d homographyFromQuads(const Corners& from, const Corners& to) {
  if (hasCollinearTriple(from) || hasCollinearTriple(to))
    throw std::invalid_argument("homographyFromQuads: degenerate quadrilateral (three collinear corners)");
  // Unknowns h11..h32 (h33 = 1): two equations per correspondence.
  Eigen::Matrix<double, 8, 8> A;
  Eigen::Matrix<double, 8, 1> b;
  for (int i = 0; i < 4; ++i) {
    const double x = from[static_cast<std::size_t>(i)].x(), y = from[static_cast<std::size_t>(i)].y();
    const double u = to[static_cast<std::size_t>(i)].x(), v = to[static_cast<std::size_t>(i)].y();
    A.row(2 * i) << x, y, 1, 0, 0, 0, -u * x, -u * y;
    A.row(2 * i + 1) << 0, 0, 0, x, y, 1, -v * x, -v * y;
    b(2 * i) = u;
    b(2 * i + 1) = v;
  }
  const Eigen::Matrix<double, 8, 1> h = A.partialPivLu().solve(b);
  Eigen::Matrix3d H;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  if (!H.allFinite()) throw std::invalid_argument("homographyFromQuads: no finite homography for these corners");
  return H;
}

Corners applyHomography(const Eigen::Matrix3d& H, const Corners& q) {
  Corners out;
  for (std::size_t i = 0; i < 4; ++i) out[i] = applyHomography(H, q[i]);
  return out;
}

Eigen::Matrix<double, 8, 1> quadToVector(const Corners& q) {
  Eigen::Matrix<double, 8, 1> v;
  for (std::size_t i = 0; i < 4; ++i) v.segment<2>(static_cast<Eigen::Index>(2 * i)) = q[i];
  return v;
}

Corners quadFromVector(const Eigen::Matrix<double, 8, 1>& v) {
  Corners q;
  for (std::size_t i = 0; i < 4; ++i) q[i] = v.segment<2>(static_cast<Eigen::Index>(2 * i));
  return q;
}

Corners rectangleQuad(double width, double height) {
  return {Eigen::Vector2d(0, 0), Eigen::Vector2d(width, 0), Eigen::Vector2d(width, height), Eigen::Vector2d(0, height)};
}

double quadArea(const Corners& q) {
  double a = 0;
  for (std::size_t i = 0; i < 4; ++i) a += cross(q[i], q[(i + 1) % 4]);
  return 0.5 * a;
}

std::string toString(QuadDefect defect) {
  switch (defect) {
    case QuadDefect::None: return "none";
    case QuadDefect::NonFinite: return "non-finite";
    case QuadDefect::Collinear: return "collinear";
    case QuadDefect::NotConvex: return "not convex";
    case QuadDefect::Mirrored: return "mirrored";
    case QuadDefect::TooSmall: return "too small";
  }
  return "unknown";
}

QuadCheck checkQuad(const Corners& q, double min_area) {
  for (const auto& p : q)
    if (!p.allFinite()) return {QuadDefect::NonFinite, "non-finite corner coordinate"};
  if (hasCollinearTriple(q)) return {QuadDefect::Collinear, "three corners are collinear"};
  // Convex with the TL,TR,BR,BL orientation: every turn has the same positive sign.
  int positive = 0, negative = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const double c = cross(q[(i + 1) % 4] - q[i], q[(i + 2) % 4] - q[(i + 1) % 4]);
    (c > 0 ? positive : negative)++;
  }
  if (positive != 4 && negative != 4) return {QuadDefect::NotConvex, "quadrilateral is not convex (or its edges cross)"};
  if (negative == 4)
    return {QuadDefect::Mirrored, "corners are not in TL, TR, BR, BL order (mirrored quadrilateral)"};
  if (quadArea(q) < min_area) {
    std::ostringstream os;
    os << "quadrilateral area " << quadArea(q) << " px^2 is below " << min_area;
    return {QuadDefect::TooSmall, os.str()};
  }
  return {};
}

double cornerError(const Corners& a, const Corners& b) {
  double s = 0;
  for (std::size_t i = 0; i < 4; ++i) s += (a[i] - b[i]).squaredNorm();
  return std::sqrt(s / 4.0);
}

Corners parseQuad(const std::string& text) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      throw std::invalid_argument("corners \"" + text + "\": \"" + item + "\" is not a number");
    }
    if (item.find_first_not_of(" \t", used) != std::string::npos)
      throw std::invalid_argument("corners \"" + text + "\": \"" + item + "\" is not a number");
    if (!std::isfinite(v)) throw std::invalid_argument("corners \"" + text + "\": non-finite value");
    values.push_back(v);
  }
  if (values.size() != 8)
    throw std::invalid_argument("corners \"" + text + "\": expected 8 comma-separated numbers x0,y0,...,x3,y3, got " +
                                std::to_string(values.size()));
  Corners q;
  for (std::size_t i = 0; i < 4; ++i) q[i] = Eigen::Vector2d(values[2 * i], values[2 * i + 1]);
  return q;
}

}  // namespace invjac
