#include "sim/airframe.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sim/units.hpp"

namespace uavform {

double WrapPi(double angle_rad) {
  double a = std::fmod(angle_rad + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

double IsaDensity_kgpm3(double altitude_m) {
  constexpr double kRho0 = 1.225;        // kg/m^3, sea level
  constexpr double kT0 = 288.15;         // K
  constexpr double kLapse = 0.0065;      // K/m
  constexpr double kR = 287.05287;       // J/(kg K), dry air
  constexpr double kExponent = kStandardGravity_mps2 / (kR * kLapse) - 1.0;  // 4.2559
  if (!(altitude_m > -1000.0 && altitude_m < 11000.0)) {
    std::ostringstream msg;
    msg << "IsaDensity_kgpm3(): altitude " << altitude_m << " m is outside the ISA troposphere [-1000, 11000) m";
    throw std::invalid_argument(msg.str());
  }
  return kRho0 * std::pow(1.0 - kLapse * altitude_m / kT0, kExponent);
}

AeroForces Aerodynamics(double V_mps, double alpha_rad, const Airframe& a, const Environment& env) {
  const double qbar_S = 0.5 * env.density_kgpm3 * V_mps * V_mps * a.wing_area_m2;
  const double cl = a.cl0 + a.cl_alpha_per_rad * alpha_rad;
  const double cd = a.cd0 + a.k_induced * cl * cl;
  return {qbar_S * cl, qbar_S * cd};
}

UavStateRate Dynamics(const UavState& s, const UavInput& u, const Airframe& a, const Environment& env) {
  const AeroForces f = Aerodynamics(s.V_mps, u.alpha_rad, a, env);
  const double m = a.mass_kg;
  const double g = env.gravity_mps2;
  const double cg = std::cos(s.gamma_rad), sg = std::sin(s.gamma_rad);
  const double normal_N = u.thrust_N * std::sin(u.alpha_rad) + f.lift_N;  // force normal to the path, in the symmetry plane
  UavStateRate r;
  r.dx_mps = s.V_mps * cg * std::cos(s.psi_rad);
  r.dy_mps = s.V_mps * cg * std::sin(s.psi_rad);
  r.dz_mps = s.V_mps * sg;
  r.dV_mps2 = (u.thrust_N * std::cos(u.alpha_rad) - f.drag_N) / m - g * sg;
  r.dgamma_radps = (normal_N * std::cos(u.sigma_rad) - m * g * cg) / (m * s.V_mps);
  r.dpsi_radps = normal_N * std::sin(u.sigma_rad) / (m * s.V_mps * cg);
  return r;
}

Trim SolveTrim(double V_mps, const Airframe& a, const Environment& env) {
  if (!(V_mps > 0.0)) {
    std::ostringstream msg;
    msg << "SolveTrim(): cruise speed must be positive, got " << V_mps << " m/s";
    throw std::invalid_argument(msg.str());
  }
  const double m = a.mass_kg, g = env.gravity_mps2;
  const double qS = 0.5 * env.density_kgpm3 * V_mps * V_mps * a.wing_area_m2;
  // Initial guess: lift carries the weight, thrust equals drag.
  double alpha = (m * g / qS - a.cl0) / a.cl_alpha_per_rad;
  double thrust = Aerodynamics(V_mps, alpha, a, env).drag_N;
  Trim t;
  t.V_mps = V_mps;
  constexpr int kMaxIterations = 50;
  constexpr double kResidualTol = 1e-12;  // m/s^2
  for (int it = 1; it <= kMaxIterations; ++it) {
    const AeroForces f = Aerodynamics(V_mps, alpha, a, env);
    const double cl = a.cl0 + a.cl_alpha_per_rad * alpha;
    const double r1 = (thrust * std::cos(alpha) - f.drag_N) / m;
    const double r2 = (thrust * std::sin(alpha) + f.lift_N - m * g) / m;
    // Analytic Jacobian of (r1, r2) with respect to (alpha, T).
    const double dD_dalpha = qS * 2.0 * a.k_induced * cl * a.cl_alpha_per_rad;
    const double j11 = (-thrust * std::sin(alpha) - dD_dalpha) / m, j12 = std::cos(alpha) / m;
    const double j21 = (thrust * std::cos(alpha) + qS * a.cl_alpha_per_rad) / m, j22 = std::sin(alpha) / m;
    const double det = j11 * j22 - j12 * j21;
    alpha -= (j22 * r1 - j12 * r2) / det;
    thrust -= (-j21 * r1 + j11 * r2) / det;
    t.iterations = it;
    const AeroForces fn = Aerodynamics(V_mps, alpha, a, env);
    const double n1 = (thrust * std::cos(alpha) - fn.drag_N) / m;
    const double n2 = (thrust * std::sin(alpha) + fn.lift_N - m * g) / m;
    t.residual = std::max(std::abs(n1), std::abs(n2));
    if (t.residual < kResidualTol) break;
  }
  if (!(t.residual < 1e-9) || !(std::abs(alpha) < DegToRad(30.0)) || !(thrust > 0.0)) {
    std::ostringstream msg;
    msg << "SolveTrim(): no level trim at V = " << V_mps << " m/s (alpha = " << RadToDeg(alpha)
        << " deg, T = " << thrust << " N, residual " << t.residual << " m/s^2); check mass, wing area and density";
    throw std::runtime_error(msg.str());
  }
  t.alpha_rad = alpha;
  t.thrust_N = thrust;
  return t;
}

}  // namespace uavform
