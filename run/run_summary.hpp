#pragma once
/// @file run_summary.hpp
/// summary.json, typed: what a run found and how it was set up. The keys
/// are spelled once, in run_summary.cpp, where a single list gives each
/// key its member, its JSON type and its range; the writer (SummaryJson)
/// and the reader (ParseSummary) both walk that list. docs/output-format.md
/// describes the keys for people.
///
/// Every key is optional: other programs (and older versions of uavform)
/// may write fewer, so a member is std::optional, empty when the key is
/// absent. A key whose value may be null (a run that never converged) is a
/// std::optional of a std::optional: absent, null, or a value. Unknown keys
/// are ignored. SI units throughout, except the angles in degrees that the
/// file has always held (trim.alpha_deg, input_limits.*_deg).

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "run/schema.hpp"

namespace uavform::run {

/// A value that may be absent (not recorded) or null (recorded as none).
template <class T>
using Nullable = std::optional<std::optional<T>>;

/// The level cruise trim (summary.json "trim").
struct TrimSummary {
  std::optional<double> alpha_deg, thrust_N, V_mps, residual_mps2;
};

/// The input limits of the autopilot ("input_limits").
struct InputLimitsSummary {
  std::optional<double> thrust_min_N, thrust_max_N, alpha_min_deg, alpha_max_deg, bank_max_deg;
};

/// The scene's settings that decide the run ("settings").
struct SettingsSummary {
  std::optional<Eigen::Vector3d> q_leader, r_leader, q_follower, r_follower, c, d;
  std::optional<double> weight_scale;
  std::optional<Eigen::Vector3d> chi0;
  std::optional<std::string> chi0_start;
  std::optional<double> tolerance;
  std::optional<long long> max_iterations;
  std::optional<std::string> limiter;
  std::optional<double> dv_max_mps;
  std::optional<Eigen::Vector3d> kp, kd, actuator_tau_s;
  std::optional<double> altitude_m;
  std::optional<Eigen::Vector3d> cruise_velocity_mps;
  std::optional<std::string> integrator;
  std::optional<double> rtol;
};

/// The air ("atmosphere"; absent for runs made before it could be set).
struct AtmosphereSummary {
  std::optional<Eigen::Vector3d> wind_steady_mps;
  std::optional<std::string> wind_shear;  ///< "none" or "log"
  std::optional<double> wind_z0_m, ground_altitude_m;
  std::optional<std::string> turbulence_model;  ///< "none" or "dryden"
  std::optional<double> turbulence_w20_mps;
  std::optional<std::string> turbulence_field;  ///< "frozen" or "per_uav"
  std::optional<long long> turbulence_seed;
  std::optional<std::vector<double>> gust_start_s, gust_length_m;
  std::optional<std::vector<Eigen::Vector3d>> gust_amplitude_mps;
};

/// The safety filter's settings ("safety").
struct SafetySummary {
  std::optional<bool> enabled;
  std::optional<double> min_distance_m, sensing_radius_m, alpha1_per_s, alpha2_per_s, tau_v_s, leader_share, stall_margin_mps;
};

/// Who holds which slot: UAV id -> 0 for the leader, 1..M for followers.
using SlotMap = std::map<std::string, long long>;

struct RunSummary {
  std::optional<std::string> scene, description;
  std::optional<std::string> status;  ///< completed, envelope_exit or integrator_failure
  std::optional<std::string> status_message;
  std::optional<double> t_stop_s;
  std::optional<std::string> leader;
  std::optional<SlotMap> assignment;
  std::optional<double> assignment_cost_m;
  std::optional<bool> assignment_pinned;
  std::optional<std::string> assignment_solver;
  std::optional<std::string> optimal_leader;
  std::optional<SlotMap> optimal_assignment;
  std::optional<double> optimal_assignment_cost_m;
  std::optional<std::vector<Eigen::Vector3d>> slots_m;  ///< d_i, slot i+1's offset from the leader
  std::optional<Eigen::Vector3d> w0_m2;
  std::optional<double> converged_w_m2;      ///< varsigma_2
  Nullable<double> t_converged_s;            ///< null: never converged
  Nullable<double> t_converged_1m2_s;        ///< the same for the paper's 1 m^2
  Nullable<Eigen::Vector3d> w_final_m2;      ///< null: no output sample
  std::optional<double> min_separation_m, min_separation_t_s;
  std::optional<std::vector<std::string>> min_separation_pair;  ///< the two UAVs that came closest
  TrimSummary trim;
  std::optional<double> pi_iterations_mean;
  std::optional<long long> pi_iterations_max;
  std::optional<long long> pi_unconverged_calls, sng_calls;
  std::optional<double> input_saturation_fraction;
  InputLimitsSummary input_limits;
  std::optional<Eigen::Vector3d> relative_origin_m, relative_velocity_mps;  ///< the relative-motion frame at t = 0
  std::optional<double> length_m, semi_span_m, cg_fraction;                 ///< the airframe, for drawing it
  std::optional<std::string> scene_source;
  SettingsSummary settings;
  std::optional<double> t_end_s, control_rate_hz, output_rate_hz, wall_time_s;
  std::optional<std::string> integrator_method;
  std::optional<long long> integrator_steps, integrator_rhs_evals;
  std::optional<long long> cvode_steps, cvode_rhs_evals;  ///< folders written before the integrator could be chosen
  std::optional<std::vector<std::string>> command;        ///< the command line that made the run
  AtmosphereSummary atmosphere;
  SafetySummary safety;
  std::optional<std::string> controller_kind;  ///< "sng", "pd_slot" or "consensus"
  std::optional<double> controller_gain_per_s;
  std::optional<double> safety_active_fraction;      ///< UAV-control-samples the filter changed
  std::optional<long long> safety_infeasible_samples;  ///< UAV-control-samples it could only minimise the violation
};

/// The text of summary.json: every member that holds a value, pretty-printed
/// with two spaces, keys in byte order, ending in a newline. Strings that
/// are not valid UTF-8 are written with \xHH for the invalid bytes.
std::string SummaryJson(const RunSummary& s);

/// Parses and checks summary.json's text: JSON with no key twice in one
/// object, each known key of its type and within its range, status one of
/// the three, and what it says of the formation (leader, assignment) the
/// same as trajectory.csv's roles. Throws RunFolderError "FILE:LINE: KEY:
/// reason".
RunSummary ParseSummary(const std::string& text, const std::filesystem::path& file, const std::vector<UavRole>& roles);

/// One setting as the run report shows it.
struct SettingEntry {
  std::string key;    ///< "q_leader"
  std::string exact;  ///< the value as JSON text, to compare two runs exactly
  std::string shown;  ///< for people: numbers as %g, vectors as "[a, b, c]"
};

/// The settings that hold a value, in key order.
std::vector<SettingEntry> SettingEntries(const SettingsSummary& s);

}  // namespace uavform::run
