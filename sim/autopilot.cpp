#include "sim/autopilot.hpp"

#include <algorithm>
#include <cmath>

#include "sim/units.hpp"

namespace uavform {

const char* ToString(LimiterKind k) {
  switch (k) {
    case LimiterKind::kNone: return "none";
    case LimiterKind::kClamp: return "clamp";
    case LimiterKind::kTanh: return "tanh";
  }
  return "unknown";
}

Eigen::Vector3d LimitVelocityCommand(const Eigen::Vector3d& dv_mps, const VelocityLimiter& lim) {
  switch (lim.kind) {
    case LimiterKind::kNone: return dv_mps;
    case LimiterKind::kClamp: return dv_mps.cwiseMax(-lim.dv_max_mps).cwiseMin(lim.dv_max_mps);
    case LimiterKind::kTanh:
      return dv_mps.unaryExpr([&](double v) { return lim.dv_max_mps * std::tanh(v / lim.dv_max_mps); });
  }
  return dv_mps;
}

FlightPathTarget DesiredFlightPath(const Eigen::Vector3d& cruise_velocity_mps, const Eigen::Vector3d& dv_cmd_mps) {
  const Eigen::Vector3d vd = cruise_velocity_mps + dv_cmd_mps;
  FlightPathTarget t;
  t.V_mps = vd.norm();
  if (t.V_mps > 0.0) {
    t.gamma_rad = std::asin(std::clamp(vd.z() / t.V_mps, -1.0, 1.0));
    t.psi_rad = std::atan2(vd.y(), vd.x());
  }
  return t;
}

AutopilotOutput AutopilotCommand(const UavState& s, const UavStateRate& rate, const FlightPathTarget& target,
                                 double cruise_speed_mps, const UavInput& trim, const AutopilotGains& gains,
                                 const InputLimits& limits) {
  const Eigen::Vector3d e(( s.V_mps - target.V_mps) / cruise_speed_mps, s.gamma_rad - target.gamma_rad,
                          WrapPi(s.psi_rad - target.psi_rad));
  const Eigen::Vector3d e_dot(rate.dV_mps2 / cruise_speed_mps, rate.dgamma_radps, rate.dpsi_radps);
  const Eigen::Vector3d u = Eigen::Vector3d(trim.thrust_N, trim.alpha_rad, trim.sigma_rad) -
                            gains.kp.cwiseProduct(e) - gains.kd.cwiseProduct(e_dot);
  AutopilotOutput out;
  out.command.thrust_N = std::clamp(u[0], limits.thrust_min_N, limits.thrust_max_N);
  out.command.alpha_rad = std::clamp(u[1], limits.alpha_min_rad, limits.alpha_max_rad);
  out.command.sigma_rad = std::clamp(u[2], -limits.sigma_max_rad, limits.sigma_max_rad);
  out.saturated = out.command.thrust_N != u[0] || out.command.alpha_rad != u[1] || out.command.sigma_rad != u[2];
  return out;
}

}  // namespace uavform
