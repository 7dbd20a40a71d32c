#pragma once
/// @file sng.hpp
/// Multiplayer Stackelberg-Nash game (SNG) of Zhu & Wu, Section 4, solved by
/// the policy iteration of Algorithm 1, read per axis (every matrix of the
/// problem is diagonal, so the game separates into one scalar-state game per
/// axis a in {x, y, z}).
///
/// Utilities (17)-(18), with ||w||_Q = 1/2 w^T Q w:
///   r_0 = 1/2 q_0 w^2 + R_0 u^2,   u = dV_0 + sum_j C_j dV_j
///   r_j = 1/2 q_j w^2 + R_j v^2,   v = dV_j + D_j dV_0
/// Policies (28)-(30), with chi_i = dJ_i/dw and K = 1 - sum_j C_j D_j:
///   dV_j = -D_j dV_0 - 1/2 R_j^-1 b_j chi_j
///   dV_0 = 1/2 (K R_0 K)^-1 (sum_j b_j D_j - b_0) chi_0
///        + 1/2 K^-1 sum_j C_j R_j^-1 b_j chi_j
/// These are the stationary points of the Hamiltonians (25)-(27) of the
/// followers, and of the leader with the followers' responses substituted.
///
/// Algorithm 1 per axis: from chi^0, repeat
///   dV^{l+1} = policies(chi^l);  f = b_0 dV_0 + sum_j b_j dV_j  (= dw/dt)
///   chi_i^{l+1} = -r_i(dV^{l+1}) / f                             (steps 4-5)
/// until max_i |chi_i^{l+1} - chi_i^l| <= tolerance (varsigma_1) or the cap.
/// The returned policy is dV^{l+1} = policies(chi^l), so each player's HJB
/// residual r_i + chi_i^l f equals (chi_i^l - chi_i^{l+1}) f and is bounded by
/// tolerance * |f| at convergence.
///
/// Degenerate cases (never NaN or infinity):
///  - w_a <= kAtRestW_m2: the axis is at rest; dV = 0, chi = chi^0.
///  - |f_a| <= kDegenerateRate * (sum of |b dV| terms) or f_a = 0: the HJB
///    equation no longer determines chi; iteration on that axis stops and the
///    last finite policy is kept (flagged kDegenerate, counted converged).
///  - a non-finite intermediate (finite input whose products overflow, such
///    as w^2 or B dV above 1e308, or an iteration that diverges): dV = 0 on
///    that axis, flagged kDiverged, the call counted unconverged.
/// Non-finite input (w, B), non-positive q or r, negative c or d, K <= 0,
/// a zero or non-finite chi^0, a non-positive tolerance or a cap below 1 are
/// caller errors: SolveSng() throws std::invalid_argument naming the value.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "sim/formation.hpp"

namespace uavform {

/// w at or below this (m^2) counts as exactly reached on that axis.
inline constexpr double kAtRestW_m2 = 1e-12;
/// Relative size below which sum B dV counts as vanished.
inline constexpr double kDegenerateRate = 1e-12;

/// Diagonal weights of the game; followers share one set (as in the paper).
struct GameWeights {
  Eigen::Vector3d q_leader{1, 1, 1};
  Eigen::Vector3d r_leader{1, 1, 1};
  Eigen::Vector3d q_follower{1, 1, 1};
  Eigen::Vector3d r_follower{1, 1, 1};
  Eigen::Vector3d c{0.2, 0.2, 0.2};  ///< C_j: follower j's weight in the leader's utility
  Eigen::Vector3d d{0.4, 0.4, 0.4};  ///< D_j: the leader's weight in follower j's utility
};

struct SngSettings {
  Eigen::Vector3d chi0{1, 1, 1};  ///< initial costate of every player (Algorithm 1, step 1)
  double tolerance = 1e-5;        ///< varsigma_1
  int max_iterations = 100;
};

enum class AxisStatus { kIterated, kAtRest, kDegenerate, kDiverged };
const char* ToString(AxisStatus s);

/// Velocity commands (relative to cruise) for every player.
struct SngPolicy {
  Eigen::Vector3d dv_leader_mps = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> dv_follower_mps;
};

struct SngResult {
  SngPolicy policy;
  Eigen::Vector3d chi_leader = Eigen::Vector3d::Zero();  ///< costate that produced the policy
  std::vector<Eigen::Vector3d> chi_follower;
  int iterations = 0;                       ///< max over axes
  double final_delta_chi = 0;               ///< max over axes and players of the last |chi^{l+1} - chi^l|
  Eigen::Vector3d hjb_residual_max = Eigen::Vector3d::Zero();  ///< per axis max_i |r_i + chi_i f|
  Eigen::Vector3d dw_dt_m2ps = Eigen::Vector3d::Zero();        ///< f = sum B dV at the policy
  std::array<AxisStatus, 3> axis_status{AxisStatus::kIterated, AxisStatus::kIterated, AxisStatus::kIterated};
  bool converged = false;
};

/// K = 1 - N C D per axis; must be nonzero (the scene requires > 0).
Eigen::Vector3d LeaderGainK(const GameWeights& g, int n_followers);

/// Policies (29)-(30) for given costates.
SngPolicy EvaluatePolicies(const FormationDeviation& f, const GameWeights& g, const Eigen::Vector3d& chi_leader,
                           const std::vector<Eigen::Vector3d>& chi_follower);

/// Utilities (17)-(18) per axis for a given policy profile.
struct Utilities {
  Eigen::Vector3d leader = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> follower;
};
Utilities EvaluateUtilities(const FormationDeviation& f, const GameWeights& g, const SngPolicy& p);

/// Costates to start Algorithm 1 from instead of SngSettings::chi0, such as
/// the previous control sample's converged ones (scene option
/// chi0 = "previous"). Per axis, they are used only when every player's value
/// there is finite, nonzero and of the sign of SngSettings::chi0 on that axis
/// (the sign selects the stabilising root); otherwise that axis starts from
/// SngSettings::chi0. Not an approximation: the stopping rule is the same, so
/// the fixed point is the same, within tolerance, and only the number of
/// iterations to reach it changes.
struct SngWarmStart {
  Eigen::Vector3d chi_leader = Eigen::Vector3d::Ones();
  std::vector<Eigen::Vector3d> chi_follower;  ///< one per follower, in the order of FormationDeviation
};

/// Algorithm 1, from s.chi0, or per axis from *warm when it is usable there.
SngResult SolveSng(const FormationDeviation& f, const GameWeights& g, const SngSettings& s,
                   const SngWarmStart* warm = nullptr);

}  // namespace uavform
