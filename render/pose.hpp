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

namespace uavform::render {

inline Eigen::Matrix3f AttitudeMatrix(double psi_rad, double theta_rad, double sigma_rad) {
  return (Eigen::AngleAxisf(static_cast<float>(psi_rad), Eigen::Vector3f::UnitZ()) *
          Eigen::AngleAxisf(static_cast<float>(-theta_rad), Eigen::Vector3f::UnitY()) *
          Eigen::AngleAxisf(static_cast<float>(-sigma_rad), Eigen::Vector3f::UnitX()))
      .toRotationMatrix();
}

}  // namespace uavform::render
