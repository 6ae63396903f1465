#pragma once
// Four image points in the corner order of docs/design.md: top-left, top-right,
// bottom-right, bottom-left. The scene projects a target to Corners, the
// tracker's warps are quadrilaterals of the same type.
#include <Eigen/Core>
#include <array>

namespace invjac {

using Corners = std::array<Eigen::Vector2d, 4>;

}  // namespace invjac
