#pragma once
// Angles in degrees where people read them (scenario files, tables), radians
// everywhere inside: 30 * kDegree is 30° in radians.

namespace invjac {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegree = kPi / 180.0;

}  // namespace invjac
