#pragma once
/// @file closed_loop.hpp
/// Algorithm 2 of Zhu & Wu: task assignment, then per control sample
/// (zero-order hold) Algorithm 1 (or a baseline, baseline_controllers.hpp),
/// the command limiter, the safety filter (safety_filter.hpp), and the
/// auxiliary controller (52)-(56) with first-order actuators driving the
/// point-mass dynamics (1)-(6), in calm or moving air (atmosphere.hpp),
/// integrated continuously by SUNDIALS: CVODE's Adams method with
/// fixed-point iteration, or ARKODE's explicit Runge-Kutta pair
/// (Scenario::integrator, ode_integrator.hpp).
///
/// State per UAV (9): x, y, z, V, gamma, psi (air-relative), and the
/// actuator outputs T, alpha, sigma. The integrator is restarted at every
/// control sample, where the held command (and the held turbulence) jumps.
///
/// The run goes to t_end whatever w does (a last output sample is taken at
/// t_end even when it is not a multiple of the output period); the first
/// control sample with max(w) <= varsigma_2 is recorded as the convergence
/// time. It stops early,
/// with a message naming the UAV, the time and the cause, if a UAV leaves the
/// envelope where the model holds (V < v_min, |gamma| > gamma_max, a
/// non-finite state) or CVODE fails; the samples up to there are kept.

#include <Eigen/Core>
#include <array>
#include <functional>
#include <optional>
#include <span>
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
  Eigen::Vector3d wind_mps = Eigen::Vector3d::Zero();    ///< the air's velocity at the UAV (inertial)
  double safety_change_mps = 0;                          ///< |the safety filter's change of the command| (held)
};

enum class RunStatus { kCompleted, kEnvelopeExit, kIntegratorFailure };
const char* ToString(RunStatus s);

/// What a run found. The samples themselves go to a SampleSink as the run
/// produces them (a file, or memory for tests): the result holds only what
/// summaries need, so its size does not depend on the run's length.
struct SimulationResult {
  TaskPlan plan;
  Trim trim;
  std::vector<int> slot_number;  ///< per UAV: 0 for the leader, 1..M for followers

  Eigen::Vector3d w0_m2 = Eigen::Vector3d::Zero();  ///< w at t = 0, from the start positions
  std::optional<Eigen::Vector3d> w_final_m2;        ///< w at the last output sample
  std::optional<double> t_converged_s;              ///< first control sample with max(w) <= converged_w_m2
  std::optional<double> t_converged_1m2_s;          ///< the same for the paper's varsigma_2 = 1 m^2
  double min_separation_m = 0;
  double min_separation_t_s = 0;
  std::array<int, 2> min_separation_pair{0, 1};  ///< the UAVs (indices) that came closest
  double start_separation_m = 0;                 ///< the closest pair at t = 0
  double pi_iterations_mean = 0;
  int pi_iterations_max = 0;
  int pi_unconverged_calls = 0;
  int sng_calls = 0;
  double input_saturation_fraction = 0;  ///< UAV-control-samples with any input clipped
  double safety_active_fraction = 0;     ///< UAV-control-samples in which the safety filter changed the command
  long safety_infeasible_samples = 0;    ///< UAV-control-samples in which it could only minimise the violation
  long output_samples = 0;               ///< output times recorded

  RunStatus status = RunStatus::kCompleted;
  std::string status_message;
  double t_stop_s = 0;
  double wall_time_s = 0;
  long integrator_steps = 0;  ///< accepted steps of the integrator (Scenario::integrator)
  long rhs_evals = 0;         ///< its right-hand-side evaluations

  int n_uav() const { return static_cast<int>(slot_number.size()); }
};

/// The formation at one output time.
struct FormationSample {
  double t_s = 0;
  std::span<const UavSample> uavs;  ///< indexed like Scenario::uavs
  Eigen::Vector3d w_m2 = Eigen::Vector3d::Zero();
  int pi_iterations = 0;     ///< of the Algorithm 1 call in effect (0 before the first)
  bool pi_converged = false;  ///< of that call (false before the first)
  double pi_delta_chi = 0;     ///< its final max |chi^{l+1} - chi^l|
  double pi_hjb_residual = 0;  ///< its max HJB residual over axes and players
};

/// Receives a run's output samples as they are produced.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  /// Once, after the task assignment and the trim, before the first sample
  /// (header has plan, trim and slot_number).
  virtual void Begin(const SimulationResult& header) { (void)header; }
  virtual void Record(const FormationSample& sample) = 0;
};

/// Keeps every sample in memory: for tests, benchmarks and small runs.
class SampleRecorder final : public SampleSink {
 public:
  void Begin(const SimulationResult& header) override { n_uav_ = header.n_uav(); }
  void Record(const FormationSample& s) override;

  // samples[k * n_uav + u] is UAV u at t_s[k].
  std::vector<double> t_s;
  std::vector<UavSample> samples;
  std::vector<Eigen::Vector3d> w_m2;
  std::vector<int> pi_iterations;
  std::vector<char> pi_converged;
  std::vector<double> pi_delta_chi;
  std::vector<double> pi_hjb_residual;

  int n_uav() const { return n_uav_; }
  const UavSample& at(int k, int u) const { return samples[static_cast<size_t>(k) * n_uav_ + u]; }

 private:
  int n_uav_ = 0;
};

/// Called at every control sample with the simulated time (s). It may throw
/// (e.g. to stop an interrupted run); the exception leaves RunClosedLoop.
using ProgressFn = std::function<void(double t_s)>;

/// Runs the scenario from t = 0 to t_end_s, giving each output sample to
/// sink (if any): every output time k / output_rate_hz <= t_end_s, and
/// t_end_s itself. Throws std::invalid_argument for an inconsistent
/// scenario; run-time failures end in status, not exceptions.
SimulationResult RunClosedLoop(const Scenario& s, SampleSink* sink = nullptr, const ProgressFn& progress = {});

/// Formation deviation w (and B) of recorded sample k (leader and slots from result).
FormationDeviation FormationDeviationAt(const SampleRecorder& rec, const SimulationResult& r, const Scenario& s, int k);

}  // namespace uavform
