#pragma once
/// @file safety_filter.hpp
/// A collision-avoidance filter between the method's velocity commands and
/// the autopilot ([safety] in scene files). Per UAV i and control sample,
///
///   dV_i = argmin |dV - dV_i,method|^2
///   subject to  |dV_a| <= dv_max per axis a        (the limiter's box; none without a limiter)
///               e_i . (V + dV - W_i) >= v_min + m  (airspeed along the path: no stall)
///               for every neighbour j within the sensing radius:
///               -p_ij . dV <= rho_ij (tau_v / 2) [2 |v_ij|^2 + 2 (a1 + a2 - 1/tau_v) p_ij . v_ij + a1 a2 h_ij]
///
/// with V the cruise ground velocity, W_i the wind the autopilot knows at i,
/// e_i = (V - W_i) / |V - W_i|, p_ij = p_i - p_j and v_ij = v_i - v_j the
/// pair's relative position and ground velocity, and h_ij = |p_ij|^2 - D^2.
///
/// Derivation. The tracking loop is not instantaneous: model it as
/// dv_i/dt = (V + dV_i - v_i) / tau_v. Then dh/dt = 2 p.v and
/// d2h/dt2 = 2 |v|^2 + (2 / tau_v) p . (dV_i - dV_j - v), and the
/// second-order barrier condition d2h/dt2 + (a1 + a2) dh/dt + a1 a2 h >= 0
/// (h stays positive when both roots -a1, -a2 are stable) is the half-space
/// -p . (dV_i - dV_j) <= (tau_v / 2) [...] above. Each UAV of the pair takes
/// its share rho_ij of the right-hand side, rho_ij + rho_ji = 1: between
/// followers 1/2 each; the leader yields least (rho = leader_share for its
/// side, 1 - leader_share for the follower's), so the formation's reference
/// moves as little as possible.
///
/// Solved exactly (sim/small_qp.hpp). When the constraints cannot all hold,
/// the box and the stall margin are kept and the pair constraints relaxed
/// by the least common distance that lets them (the least violation); the
/// sample is counted as infeasible.

#include <Eigen/Core>
#include <span>
#include <vector>

namespace uavform {

/// [safety]. Defaults that keep the paper's loop apart: D = 7 m (the 3.66 m
/// wing span and a tracking margin), a1 = a2 = 2 /s, tau_v = 1 s (the loop's
/// measured step responses are about 1.0 s along x, 0.6-0.7 s across).
struct SafetySpec {
  bool enabled = false;
  double min_distance_m = 7.0;    ///< D
  double sensing_radius_m = 60.0;  ///< neighbours farther away are not constrained
  double alpha1_per_s = 2.0;
  double alpha2_per_s = 2.0;
  double tau_v_s = 1.0;            ///< the tracking loop's assumed time constant
  double leader_share = 0.1;       ///< rho of the leader's side of a pair with it
  double stall_margin_mps = 2.0;   ///< above the envelope's v_min
};

/// What the filter sees of the formation at one control sample.
struct SafetyInput {
  std::span<const Eigen::Vector3d> positions_m;         ///< p_i, inertial
  std::span<const Eigen::Vector3d> velocities_mps;      ///< v_i over the ground
  std::span<const Eigen::Vector3d> known_wind_mps;      ///< W_i
  std::span<const Eigen::Vector3d> commands_mps;        ///< dV_i of the method, after the limiter
  int leader = 0;
  Eigen::Vector3d cruise_velocity_mps = Eigen::Vector3d::Zero();
  double box_mps = 0;  ///< the limiter's |dV| per axis; 0: no box
  double v_min_mps = 0;
};

struct SafetyOutput {
  std::vector<Eigen::Vector3d> commands_mps;  ///< the filtered dV_i
  std::vector<char> active;                   ///< per UAV: the command was changed
  std::vector<char> infeasible;               ///< per UAV: only the least violation was possible
};

/// The pair constraint's right-hand side before the share: (tau_v / 2) [2
/// |v|^2 + 2 (a1 + a2 - 1/tau_v) p . v + a1 a2 (|p|^2 - D^2)].
double PairBarrierBound(const SafetySpec& s, const Eigen::Vector3d& p_ij, const Eigen::Vector3d& v_ij);

/// rho_ij for UAV i against j.
double PairShare(const SafetySpec& s, int i, int j, int leader);

/// Filters every UAV's command.
SafetyOutput FilterCommands(const SafetySpec& spec, const SafetyInput& in);

/// The smallest distance between two slots of a formation, the leader's
/// place (the origin) included, and the pair: -1 for the leader, else the
/// slot's index.
struct SlotSpacing {
  double distance_m = 0;
  int a = -1, b = -1;
};
SlotSpacing ClosestSlots(const std::vector<Eigen::Vector3d>& slots_m);

}  // namespace uavform
