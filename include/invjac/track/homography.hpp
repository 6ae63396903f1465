#pragma once
// Plane-to-image homographies described by where they send 4 corners, and the
// geometric sanity checks the tracker relies on.
//
// Corner order everywhere: TL, TR, BR, BL (docs/design.md).
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "invjac/geometry/corners.hpp"

namespace invjac {


// The homography H (h33 = 1) with H * from[i] ~ to[i] for the 4 corners,
// solved exactly (8x8 linear system). Throws std::invalid_argument when either
// quad is degenerate (3 collinear corners).
Eigen::Matrix3d homographyFromQuads(const Corners& from, const Corners& to);

// Maps a point through H (with the projective division).
inline Eigen::Vector2d applyHomography(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = H * Eigen::Vector3d(p.x(), p.y(), 1.0);
  return Eigen::Vector2d(q.x() / q.z(), q.y() / q.z());
}
Corners applyHomography(const Eigen::Matrix3d& H, const Corners& q);

// Corners <-> 8-vector (x0, y0, ..., x3, y3).
Eigen::Matrix<double, 8, 1> quadToVector(const Corners& q);
Corners quadFromVector(const Eigen::Matrix<double, 8, 1>& v);

// The axis-aligned rectangle (0,0), (w,0), (w,h), (0,h): the reference frame
// in which templates are described.
Corners rectangleQuad(double width, double height);

// What makes a quad unusable as a warp of a template.
enum class QuadDefect { None, NonFinite, Collinear, NotConvex, Mirrored, TooSmall };
std::string toString(QuadDefect defect);  // "none", "non-finite", "collinear", ...

struct QuadCheck {
  QuadDefect defect = QuadDefect::None;
  std::string message;  // what is wrong, for people ("" when fine)
  bool ok() const { return defect == QuadDefect::None; }
};

// Checks a quad: finite coordinates, no three corners collinear, convex
// with the TL, TR, BR, BL orientation (not twisted, not mirrored), and an
// area of at least min_area.
QuadCheck checkQuad(const Corners& q, double min_area = 1.0);
inline bool isValidQuad(const Corners& q, double min_area = 1.0) { return checkQuad(q, min_area).ok(); }

// Signed area (positive for TL,TR,BR,BL in image coordinates, y down).
double quadArea(const Corners& q);

// RMS over the 4 corners of the distance between a and b (the corner error of docs/design.md).
double cornerError(const Corners& a, const Corners& b);

// Parses "x0,y0,x1,y1,x2,y2,x3,y3"; throws std::invalid_argument explaining
// what is wrong (count, non-numbers).
Corners parseQuad(const std::string& text);

}  // namespace invjac
