#pragma once
/// @file pose.hpp
/// Aircraft attitude for drawing. Body axes FLU (+x nose, +y left wing, +z
/// up); the inertial frame is z up with heading psi measured from +x toward
/// +y. The point-mass model has no attitude, so it is built from the flight
/// path and the inputs:
///   R = Rz(psi) * Ry(-theta) * Rx(-sigma),  theta = gamma + alpha
/// Ry(-theta) raises the nose by theta; Rx(-sigma) lowers the +y (left) wing
/// for positive sigma, which tilts the lift toward +y: the side that equation
/// (6) turns toward when sigma > 0 (dpsi/dt > 0).

#include <Eigen/Geometry>
#include <cmath>

namespace uavform::render {

inline Eigen::Matrix3f AttitudeMatrix(double psi_rad, double theta_rad, double sigma_rad) {
  return (Eigen::AngleAxisf(static_cast<float>(psi_rad), Eigen::Vector3f::UnitZ()) *
          Eigen::AngleAxisf(static_cast<float>(-theta_rad), Eigen::Vector3f::UnitY()) *
          Eigen::AngleAxisf(static_cast<float>(-sigma_rad), Eigen::Vector3f::UnitX()))
      .toRotationMatrix();
}

/// The attitude as drawn in a view whose display x axis points along the
/// horizontal heading heading0_rad and whose cross-track and vertical axes are
/// stretched by k (frame_renderer.hpp). The nose follows the drawn path: the
/// velocity direction u = (cos g cos(psi - h0), cos g sin(psi - h0), sin g)
/// taken through the stretch, u' = (u_x, k u_y, k u_z), then raised by alpha
/// and banked by sigma as in AttitudeMatrix:
///   psi' = atan2(u'_y, u'_x),  gamma' = atan2(u'_z, |(u'_x, u'_y)|),
///   R = AttitudeMatrix(psi', gamma' + alpha, sigma).
/// With k = 1 this is AttitudeMatrix(psi - h0, gamma + alpha, sigma): the true
/// attitude. alpha and sigma are drawn at their true size: they are angles of
/// the airframe against its path and against the vertical, not directions in
/// the stretched space.
inline Eigen::Matrix3f DrawnAttitude(double psi_rad, double gamma_rad, double alpha_rad, double sigma_rad,
                                     double heading0_rad, double k) {
  const double ux = std::cos(gamma_rad) * std::cos(psi_rad - heading0_rad);
  const double uy = k * std::cos(gamma_rad) * std::sin(psi_rad - heading0_rad);
  const double uz = k * std::sin(gamma_rad);
  return AttitudeMatrix(std::atan2(uy, ux), std::atan2(uz, std::hypot(ux, uy)) + alpha_rad, sigma_rad);
}

}  // namespace uavform::render
