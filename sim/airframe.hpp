#pragma once
/// @file airframe.hpp
/// Point-mass model of a bank-to-turn fixed-wing UAV, Zhu & Wu (Drones 2025,
/// 9(6), 439), equations (1)-(10).
///
/// Inertial frame x, y, z with z up. State (V, gamma, psi) is the flight-path
/// velocity, inclination and heading; inputs are thrust T, angle of attack
/// alpha and bank sigma.
///
///   dx/dt = V cos(gamma) cos(psi)                                 (1)
///   dy/dt = V cos(gamma) sin(psi)                                 (2)
///   dz/dt = V sin(gamma)                                          (3)
///   m dV/dt = T cos(alpha) - D - m g sin(gamma)                   (4)
///   m V dgamma/dt = (T sin(alpha) + L) cos(sigma) - m g cos(gamma) (5)
///   m V cos(gamma) dpsi/dt = (T sin(alpha) + L) sin(sigma)        (6)
///   L = qbar S C_L,  D = qbar S C_D,  qbar = rho V^2 / 2           (7)-(8)
///   C_L = C_L0 + C_Lalpha alpha,  C_D = C_D0 + kappa C_L^2         (9)-(10)
///
/// The extracted text of (5) reads "T sin(alpha) + L cos(sigma)"; (6) groups
/// the same force as (T sin(alpha) + L), which is the standard bank-to-turn
/// model, so (5) uses that grouping too. Both readings agree at sigma = 0,
/// where the trim is computed. Positive sigma turns toward +y (psi grows).

#include <Eigen/Core>
#include <stdexcept>
#include <string>

namespace uavform {

/// Airframe and aerodynamic parameters. Defaults are the paper's Tables 1 and 3
/// (a Cessna 172 scaled by 0.35).
struct Airframe {
  double mass_kg = 85.68;
  double wing_area_m2 = 2.508;
  double length_m = 3.048;
  double semi_span_m = 1.829;
  double cg_fraction = 0.37;  ///< CG position as a fraction of length from the nose
  double cl0 = 0.1211;
  double cl_alpha_per_rad = 5.397;
  double cd0 = 0.0102;
  double k_induced = 0.1073;  ///< kappa in C_D = C_D0 + kappa C_L^2
};

/// Atmosphere and gravity the aircraft flies in. Density is held constant at
/// the cruise altitude (the formation spans tens of metres of altitude).
struct Environment {
  double density_kgpm3 = 1.225;
  double gravity_mps2 = 9.80665;
};

/// ISA troposphere density (kg/m^3) at geometric altitude h (m), h < 11 km.
/// rho = rho0 (1 - L h / T0)^(g M / (R L) - 1).
double IsaDensity_kgpm3(double altitude_m);

/// Flight state of one UAV in the inertial frame.
struct UavState {
  double x_m = 0, y_m = 0, z_m = 0;
  double V_mps = 0;       ///< airspeed: the speed relative to the air (over the ground in calm air)
  double gamma_rad = 0;   ///< flight-path inclination relative to the air, positive climbing
  double psi_rad = 0;     ///< heading relative to the air, from +x toward +y
};

/// Control inputs of one UAV.
struct UavInput {
  double thrust_N = 0;
  double alpha_rad = 0;
  double sigma_rad = 0;  ///< bank; positive turns toward +y
};

/// Time derivative of UavState.
struct UavStateRate {
  double dx_mps = 0, dy_mps = 0, dz_mps = 0;
  double dV_mps2 = 0, dgamma_radps = 0, dpsi_radps = 0;
};

/// Lift and drag (N) at airspeed V and angle of attack alpha, (7)-(10).
struct AeroForces {
  double lift_N = 0;
  double drag_N = 0;
};
AeroForces Aerodynamics(double V_mps, double alpha_rad, const Airframe& a, const Environment& env);

/// Equations (1)-(6). Pure: no I/O, no globals. Requires V > 0 and |gamma| < 90 deg
/// (the model is singular there); the caller checks the envelope.
UavStateRate Dynamics(const UavState& s, const UavInput& u, const Airframe& a, const Environment& env);

/// The air's motion at a UAV: its velocity W over the ground (inertial,
/// m/s) and dW/dt along the UAV's path (m/s^2).
struct AirMotion {
  Eigen::Vector3d wind_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d wind_rate_mps2 = Eigen::Vector3d::Zero();
};

/// Equations (1)-(6) in moving air (sim/atmosphere.hpp). V, gamma and psi
/// are air-relative; with e_V = (cos g cos p, cos g sin p, sin g),
/// e_g = (-sin g cos p, -sin g sin p, cos g), e_p = (-sin p, cos p, 0):
///   dp/dt = V e_V + W                                                  (1)-(3)
///   m dV/dt = T cos(alpha) - D - m g sin(gamma) - m dW/dt . e_V          (4)
///   m V dgamma/dt = (T sin(alpha) + L) cos(sigma) - m g cos(gamma) - m dW/dt . e_g   (5)
///   m V cos(gamma) dpsi/dt = (T sin(alpha) + L) sin(sigma) - m dW/dt . e_p          (6)
/// (Newton's law for the ground acceleration V' e_V + V gamma' e_g +
/// V cos(gamma) psi' e_p + dW/dt.) Lift and drag follow the airspeed V.
/// With W = 0 and dW/dt = 0 this is Dynamics() above.
UavStateRate Dynamics(const UavState& s, const UavInput& u, const Airframe& a, const Environment& env, const AirMotion& air);

/// Straight, unaccelerated flight along a path inclined by gamma to the air
/// (level when gamma = 0).
struct Trim {
  double V_mps = 0;
  double alpha_rad = 0;
  double thrust_N = 0;
  double residual = 0;  ///< max |dV/dt|, |V dgamma/dt| at the solution (m/s^2)
  int iterations = 0;
};

/// The angle-of-attack range in which the trim is sought, |alpha| <= 30 deg:
/// the linear lift (9) of a fixed wing means nothing far beyond it (stall),
/// and a wider search finds spurious roots (alpha + 2 pi, or -163 deg with
/// negative thrust).
inline constexpr double kTrimAlphaMax_rad = 0.5235987755982988;  // 30 deg

/// No trim exists in the model's alpha range, or it needs negative thrust. what() is
/// "SolveTrim(): " + reason(); reason() says which way it fails and by how much.
class TrimError : public std::runtime_error {
 public:
  explicit TrimError(const std::string& reason) : std::runtime_error("SolveTrim(): " + reason), reason_(reason) {}
  const std::string& reason() const { return reason_; }

 private:
  std::string reason_;
};

/// Solves dV/dt = 0 and dgamma/dt = 0 at sigma = 0 and the given air-relative
/// inclination gamma for (alpha, T) with |alpha| <= kTrimAlphaMax_rad. (4)
/// gives T = (D + m g sin(gamma)) / cos(alpha), which leaves one equation
/// from (5), h(alpha) = L + (D + m g sin(gamma)) tan(alpha) - m g cos(gamma)
/// = 0. Its roots are bracketed on a 0.25 deg grid; the one nearest alpha = 0
/// is refined by Newton's method with the analytic derivative, kept inside
/// its bracket by bisection. Level flight (gamma = 0) has T >= 0; a descent
/// steeper than the glide (D + m g sin(gamma) < 0) would need T < 0.
/// A steady updraft W_z makes holding altitude a descent through the air,
/// gamma = asin(-W_z / V).
/// Throws std::invalid_argument for non-finite or non-physical input (naming
/// the parameter) or overflowing forces, and TrimError if h has no root in
/// the range (the wing carries too little or too much at every alpha) or
/// the thrust would be negative.
Trim SolveTrim(double V_mps, const Airframe& a, const Environment& env, double gamma_rad = 0.0);

}  // namespace uavform
