#include "sim/autopilot.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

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

namespace {

std::string Vec(double a, double b, double c) {
  std::ostringstream s;
  s << "[" << a << ", " << b << ", " << c << "]";
  return s.str();
}

[[noreturn]] void Refuse(const std::string& what) { throw std::invalid_argument("AutopilotCommand(): " + what); }

// Only called when the command came out non-finite or outside the limits,
// which the clipping below rules out unless the trim or the limits are bad.
[[noreturn]] void RefuseParameters(const UavInput& trim, const InputLimits& l) {
  if (!(std::isfinite(trim.thrust_N) && std::isfinite(trim.alpha_rad) && std::isfinite(trim.sigma_rad))) {
    Refuse("the trim input must be finite, got " + Vec(trim.thrust_N, trim.alpha_rad, trim.sigma_rad));
  }
  auto ordered = [](double lo, double hi) { return std::isfinite(lo) && std::isfinite(hi) && lo <= hi; };
  if (!ordered(l.thrust_min_N, l.thrust_max_N)) {
    std::ostringstream v;
    v << "[" << l.thrust_min_N << ", " << l.thrust_max_N << "] N";
    Refuse("thrust limits must be finite and ordered, got " + v.str());
  }
  if (!ordered(l.alpha_min_rad, l.alpha_max_rad)) {
    std::ostringstream v;
    v << "[" << l.alpha_min_rad << ", " << l.alpha_max_rad << "] rad";
    Refuse("alpha limits must be finite and ordered, got " + v.str());
  }
  if (!(std::isfinite(l.sigma_max_rad) && l.sigma_max_rad >= 0.0)) {
    std::ostringstream v;
    v << l.sigma_max_rad;
    Refuse("the bank limit must be finite and not negative, got " + v.str() + " rad");
  }
  Refuse("the command left the input limits");  // not reached: one of the above holds
}

// The PD value u clipped to [lo, hi]; a NaN u (a non-finite state, rate or
// target, or opposite infinite terms) holds the trim value, clipped too.
double Clip(double u, double trim, double lo, double hi) {
  const double v = std::isnan(u) ? trim : u;
  return std::min(std::max(v, lo), hi);
}

}  // namespace

AutopilotOutput AutopilotCommand(const UavState& s, const UavStateRate& rate, const FlightPathTarget& target,
                                 double cruise_speed_mps, const UavInput& trim, const AutopilotGains& gains,
                                 const InputLimits& limits) {
  const Eigen::Vector3d e(( s.V_mps - target.V_mps) / cruise_speed_mps, s.gamma_rad - target.gamma_rad,
                          WrapPi(s.psi_rad - target.psi_rad));
  const Eigen::Vector3d e_dot(rate.dV_mps2 / cruise_speed_mps, rate.dgamma_radps, rate.dpsi_radps);
  const Eigen::Vector3d u = Eigen::Vector3d(trim.thrust_N, trim.alpha_rad, trim.sigma_rad) -
                            gains.kp.cwiseProduct(e) - gains.kd.cwiseProduct(e_dot);
  AutopilotOutput out;
  out.command.thrust_N = Clip(u[0], trim.thrust_N, limits.thrust_min_N, limits.thrust_max_N);
  out.command.alpha_rad = Clip(u[1], trim.alpha_rad, limits.alpha_min_rad, limits.alpha_max_rad);
  out.command.sigma_rad = Clip(u[2], trim.sigma_rad, -limits.sigma_max_rad, limits.sigma_max_rad);
  // NaN != anything: a held channel counts as saturated.
  out.saturated = out.command.thrust_N != u[0] || out.command.alpha_rad != u[1] || out.command.sigma_rad != u[2];
  // The parameters are checked on the result, which costs a few comparisons
  // of values already at hand (this runs in every right-hand side call).
  const UavInput& c = out.command;
  if (!(c.thrust_N >= limits.thrust_min_N && c.thrust_N <= limits.thrust_max_N && c.alpha_rad >= limits.alpha_min_rad &&
        c.alpha_rad <= limits.alpha_max_rad && c.sigma_rad >= -limits.sigma_max_rad && c.sigma_rad <= limits.sigma_max_rad)) {
    RefuseParameters(trim, limits);
  }
  return out;
}

}  // namespace uavform
