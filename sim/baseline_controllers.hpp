#pragma once
/// @file baseline_controllers.hpp
/// Baselines to set the paper's game beside ([controller] in scene files),
/// flown through the same limiter, safety filter and autopilot, from the
/// same assignment. Both command velocities over the ground; the command
/// handed on is relative to the cruise velocity V, as Algorithm 1's is:
/// dV_i = v_i^c - V. The leader flies its cruise (dV_0 = 0).
///
///   pd_slot:    v_i^c = v_0 + k (p_0 + d_i - p_i)
///   consensus:  v_i^c = v_0 - k [sum_j a_ij (xi_i - xi_j) + b_i (xi_i - p_0)],
///               xi_i = p_i - d_i, all-to-all among the followers (a_ij = 1,
///               i != j) and every follower seeing the leader (b_i = 1)
///
/// with p_0, v_0 the leader's position and ground velocity, d_i follower i's
/// slot offset and k = gain_per_s. With ideal tracking (dp_i/dt = v_i^c and
/// a leader at constant velocity) the slot errors e_i = p_0 + d_i - p_i
/// obey de/dt = -k e for pd_slot, and de/dt = -k (L + B) e per axis for
/// consensus, L the followers' graph Laplacian and B = diag(b): with N
/// followers all-to-all, L + B has the eigenvalues 1 (the mode where all
/// errors are equal) and N + 1.

#include <Eigen/Core>
#include <span>
#include <vector>

namespace uavform {

enum class ControllerKind { kSng, kPdSlot, kConsensus };
const char* ToString(ControllerKind k);  ///< "sng", "pd_slot", "consensus", as in scene files

/// [controller]
struct ControllerSpec {
  ControllerKind kind = ControllerKind::kSng;  ///< the paper's game
  double gain_per_s = 0.2;                     ///< k of the baselines
};

/// The formation as the baselines see it: who leads, each follower's slot.
struct BaselineInput {
  std::span<const Eigen::Vector3d> positions_m;
  std::span<const Eigen::Vector3d> velocities_mps;  ///< over the ground
  int leader = 0;
  std::span<const int> followers;                    ///< UAV indices
  std::span<const Eigen::Vector3d> offsets_m;        ///< d_i, per follower
  Eigen::Vector3d cruise_velocity_mps = Eigen::Vector3d::Zero();
};

/// dV per UAV (indexed like positions), before the limiter.
std::vector<Eigen::Vector3d> BaselineCommands(const ControllerSpec& spec, const BaselineInput& in);

}  // namespace uavform
