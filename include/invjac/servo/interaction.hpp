#pragma once
// Interaction matrices of classic visual servoing: how image features move
// when the camera moves with twist (v, w) expressed in its own frame.
#include <Eigen/Core>
#include <vector>

#include "invjac/geometry/pose.hpp"

namespace invjac {

using Matrix26d = Eigen::Matrix<double, 2, 6>;

// Point interaction matrix (the paper's eq. 3) of a normalized image point
// (x, y) at depth Z:
//   [-1/Z,    0, x/Z,    xy, -(1+x²),  y]
//   [   0, -1/Z, y/Z, 1+y²,     -xy, -x]
// Throws std::invalid_argument for a non-positive or non-finite depth.
Matrix26d pointInteractionMatrix(double x, double y, double Z);

// The 2k x 6 stack for k points (x0, y0, x1, y1, ...), aligned with depths.
Eigen::MatrixXd pointsInteractionMatrix(const Eigen::VectorXd& xy, const std::vector<double>& depths);

// Luminance interaction matrix (Collewet, Marchand, Chaumette 2008) of one
// pixel: L_I = -(Ix Lx + Iy Ly), with (Ix, Iy) the image gradient in gray
// levels per normalized unit and Lx, Ly the rows of the point matrix.
Vector6d luminanceInteractionRow(double x, double y, double Z, double Ix, double Iy);

// Depth at normalized point (x, y) of the plane Z = 0 of the target frame
// seen at cMo: the ray (x, y, 1) cut with the plane. Throws
// std::invalid_argument when the ray is parallel to the plane or meets it
// behind the camera.
double planeDepth(const Pose& cMo, double x, double y);

}  // namespace invjac
