#pragma once
// Unit conversions at the YAML/CSV boundary (DESIGN.md "Frames, units, conventions": SI and
// radians inside; degrees and g only where a file is read or written). One definition each, so
// that no file's kDeg can mean the other direction.
#include <cmath>

namespace wtsim::units {

inline constexpr double kRadPerDeg = M_PI / 180.0;  ///< [rad/deg]
inline constexpr double kDegPerRad = 180.0 / M_PI;  ///< [deg/rad]
inline constexpr double kStandardGravity = 9.80665; ///< [m/s^2] g_n (CGPM 1901), for values in g

}  // namespace wtsim::units
