#pragma once
/// @file units.hpp
/// Unit conversions and physical constants. Everything inside uavform is SI
/// (m, s, kg, N, rad); degrees exist only at the scene-file and display boundary,
/// and they are converted here.

#include <numbers>

namespace uavform {

inline constexpr double kPi = std::numbers::pi;
/// Multiply degrees by this to get radians.
inline constexpr double kRadPerDeg = kPi / 180.0;
/// Multiply radians by this to get degrees.
inline constexpr double kDegPerRad = 180.0 / kPi;
/// Standard gravity (m/s^2), ISO 80000-3.
inline constexpr double kStandardGravity_mps2 = 9.80665;

constexpr double DegToRad(double deg) { return deg * kRadPerDeg; }
constexpr double RadToDeg(double rad) { return rad * kDegPerRad; }

/// Wraps an angle into (-pi, pi].
double WrapPi(double angle_rad);

}  // namespace uavform
