#pragma once
/// @file closed_loop.hpp
/// Algorithm 2 of Zhu & Wu: task assignment, then Algorithm 1 sampled at the
/// control rate (zero-order hold), the command limiter, the auxiliary
/// controller (52)-(56) with first-order actuators, and the point-mass
/// dynamics (1)-(6), integrated continuously by SUNDIALS CVODE.
///
/// State per UAV (9): x, y, z, V, gamma, psi, and the actuator outputs
/// T, alpha, sigma. Between control samples the UAVs are decoupled, so the
/// Jacobian is block diagonal and a banded solver (half-bandwidth 8) is exact.
/// CVODE is restarted at every control sample, where the held command jumps.
///
/// The run goes to t_end whatever w does; the first control sample with
/// max(w) <= varsigma_2 is recorded as the convergence time. It stops early,
/// with a message naming the UAV, the time and the cause, if a UAV leaves the
/// envelope where the model holds (V < v_min, |gamma| > gamma_max, a
/// non-finite state) or CVODE fails; the samples up to there are kept.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sim/airframe.hpp"
#include "sim/scenario.hpp"
#include "sim/task_plan.hpp"

namespace uavform {

/// Number of states per UAV in the integrator.
inline constexpr int kStatesPerUav = 9;

/// One UAV at one output sample.
struct UavSample {
  UavState state;
  UavInput input;                                       ///< actuator outputs
  Eigen::Vector3d dv_raw_mps = Eigen::Vector3d::Zero();  ///< Algorithm 1's output (held)
  Eigen::Vector3d dv_cmd_mps = Eigen::Vector3d::Zero();  ///< after the limiter (held)
};

enum class RunStatus { kCompleted, kEnvelopeExit, kIntegratorFailure };
const char* ToString(RunStatus s);

struct SimulationResult {
  TaskPlan plan;
  Trim trim;
  std::vector<int> slot_number;  ///< per UAV: 0 for the leader, 1..M for followers

  // Output samples; samples[k * n_uav + u] is UAV u at t_s[k].
  std::vector<double> t_s;
  std::vector<UavSample> samples;
  std::vector<Eigen::Vector3d> w_m2;
  std::vector<int> pi_iterations;   ///< of the Algorithm 1 call in effect
  std::vector<char> pi_converged;
  std::vector<double> pi_delta_chi;       ///< its final max |chi^{l+1} - chi^l|
  std::vector<double> pi_hjb_residual;    ///< its max HJB residual over axes and players

  Eigen::Vector3d w0_m2 = Eigen::Vector3d::Zero();
  std::optional<double> t_converged_s;
  double min_separation_m = 0;
  double min_separation_t_s = 0;
  double pi_iterations_mean = 0;
  int pi_iterations_max = 0;
  int pi_unconverged_calls = 0;
  int sng_calls = 0;
  double input_saturation_fraction = 0;  ///< UAV-control-samples with any input clipped

  RunStatus status = RunStatus::kCompleted;
  std::string status_message;
  double t_stop_s = 0;
  double wall_time_s = 0;
  long cvode_steps = 0;
  long rhs_evals = 0;

  int n_uav() const { return static_cast<int>(slot_number.size()); }
  const UavSample& at(int k, int u) const { return samples[static_cast<size_t>(k) * slot_number.size() + u]; }
};

/// Called at every control sample with the simulated time (s).
using ProgressFn = std::function<void(double t_s)>;

/// Runs the scenario. Throws std::invalid_argument for an inconsistent
/// scenario; run-time failures end in status, not exceptions.
SimulationResult RunClosedLoop(const Scenario& s, const ProgressFn& progress = {});

/// Formation error of the samples at index k (leader and slots from result).
FormationError FormationErrorAt(const SimulationResult& r, const Scenario& s, int k);

}  // namespace uavform
