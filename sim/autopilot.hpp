#pragma once
/// @file autopilot.hpp
/// Auxiliary tracking controller, Zhu & Wu equations (52)-(56), and the
/// velocity-command limiter that sits between Algorithm 1 and it.
///
/// Desired velocity (52): V_d = Vbar + dV_d (inertial, m/s). In the
/// trajectory frame (53)-(54):
///   V_d = |V_d|,  gamma_d = asin(V_z,d / V_d),  psi_d = atan2(V_y,d, V_x,d)
/// (atan2 covers both of the paper's formulas). Normalised error (55):
///   e = [(V - V_d)/|Vbar|, gamma - gamma_d, wrap(psi - psi_d)]
/// PD law (56) around the trim (the trim offset is implied by the paper):
///   u_cmd = u_trim - K_p o e - K_d o de/dt,   u = (T, alpha, sigma)
/// with de/dt = [dV/dt / |Vbar|, dgamma/dt, dpsi/dt] (the desired values are
/// held between control samples). u_cmd is clipped to the input limits.
///
/// Realisation: V, gamma and psi respond to u without delay, so a PD on de/dt
/// is an algebraic loop in continuous time. uavform gives each input a
/// first-order actuator, du/dt = (u_cmd - u)/tau, and evaluates de/dt with
/// the actuator's present output u. This is causal, does not chatter, and the
/// actuator output never leaves the limits because its target never does.

#include <Eigen/Core>

#include "sim/airframe.hpp"

namespace uavform {

/// Gains on e = [speed (normalised), gamma (rad), psi (rad)] giving [N, rad, rad].
/// The paper prints K_p = (100, 1, 10), K_d = (30, 0.3, 3). Its thrust gain is
/// weaker than the drag slope (about 4.5 N per m/s at cruise), so the speed
/// loop cannot follow the commands and the formation drifts apart in x; the
/// defaults raise the thrust channel to K_p = 3000, K_d = 300 and keep the
/// paper's angle gains (docs/paper-comparison.md).
struct AutopilotGains {
  Eigen::Vector3d kp{3000, 1, 10};
  Eigen::Vector3d kd{300, 0.3, 3};
};

struct InputLimits {
  double thrust_min_N = 0;
  double thrust_max_N = 400;
  double alpha_min_rad = -0.17453292519943295;  // -10 deg
  double alpha_max_rad = 0.2617993877991494;    // 15 deg
  double sigma_max_rad = 0.7853981633974483;    // 45 deg, symmetric
};

/// First-order actuator time constants (s), per input.
struct ActuatorLag {
  double thrust_s = 0.05;
  double alpha_s = 0.05;
  double sigma_s = 0.05;
};

enum class LimiterKind { kNone, kClamp, kTanh };
const char* ToString(LimiterKind k);  ///< "none", "clamp" or "tanh", as in scene files

/// Command limiter applied per axis to Algorithm 1's dV (not in the paper):
///   none: dV;  clamp: clip(dV, -L, L);  tanh: L tanh(dV / L).
struct VelocityLimiter {
  LimiterKind kind = LimiterKind::kTanh;
  double dv_max_mps = 3.0;
};
Eigen::Vector3d LimitVelocityCommand(const Eigen::Vector3d& dv_mps, const VelocityLimiter& lim);

/// Flight-path target from (52)-(54).
struct FlightPathTarget {
  double V_mps = 0;
  double gamma_rad = 0;
  double psi_rad = 0;
};
FlightPathTarget DesiredFlightPath(const Eigen::Vector3d& cruise_velocity_mps, const Eigen::Vector3d& dv_cmd_mps);

/// Output of (56) before the actuators.
struct AutopilotOutput {
  UavInput command;
  bool saturated = false;  ///< true if any channel was clipped
};

/// (55)-(56). rate is the state derivative at the present actuator output.
/// The command is always finite and within the limits: a channel whose PD
/// value is not a number (a non-finite state, rate, target, gain or cruise
/// speed, or opposite infinite terms) holds the trim value, clipped, and
/// counts as saturated; an infinite one is clipped. Throws
/// std::invalid_argument, naming the value, when the trim is not finite or
/// the limits are not finite and ordered (then no such command exists).
AutopilotOutput AutopilotCommand(const UavState& s, const UavStateRate& rate, const FlightPathTarget& target,
                                 double cruise_speed_mps, const UavInput& trim, const AutopilotGains& gains,
                                 const InputLimits& limits);

}  // namespace uavform
