#pragma once
/// @file run_data.hpp
/// Reads a run folder written by uavform (run_writer.hpp) or by any program
/// that writes the same trajectory.csv columns (schema.hpp,
/// docs/output-format.md). Only trajectory.csv is required; summary.json adds
/// the slots, the assignment and the relative-motion frame, and w.csv the
/// formation error w and Algorithm 1's diagnostics.
///
/// A run folder is input, and it is checked like a scene file: required
/// columns and keys, their types, finite values within the ranges of
/// schema.hpp, one row per UAV per time with the same UAVs at every time,
/// increasing time, one leader. Every violation is a RunFolderError
/// "FILE:LINE: column or key: reason".

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "run/run_error.hpp"
#include "run/run_summary.hpp"

namespace uavform::run {

/// One UAV at one instant (SI, inertial frame, z up).
struct TrackSample {
  double t_s = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double V_mps = 0, gamma_rad = 0, psi_rad = 0;
  double thrust_N = 0, alpha_rad = 0, sigma_rad = 0;
  Eigen::Vector3d dv_raw_mps = Eigen::Vector3d::Zero();  ///< when the columns exist
  Eigen::Vector3d dv_cmd_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d wind_mps = Eigen::Vector3d::Zero();    ///< the air's velocity at the UAV, when the columns exist
  double safety_change_mps = 0;                          ///< the safety filter's change of the command, when the column exists
};

struct UavTrack {
  std::string id;
  bool leader = false;
  int slot = 0;                      ///< 0 for the leader
  std::vector<TrackSample> samples;  ///< increasing t_s
};

/// One row of w.csv: the formation error (13) and the Algorithm 1 call in
/// effect at that time (pi_iterations 0 and pi_converged false before the
/// first call).
struct WSample {
  double t_s = 0;
  Eigen::Vector3d w_m2 = Eigen::Vector3d::Zero();
  int pi_iterations = 0;
  bool pi_converged = false;
  double pi_delta_chi = 0;
  double pi_hjb_residual = 0;
};

struct RunData {
  std::string scene;
  std::vector<UavTrack> uavs;  ///< in order of first appearance in trajectory.csv
  double t_begin_s = 0, t_end_s = 0;
  // From summary.json when present.
  std::vector<Eigen::Vector3d> slots_m;
  Eigen::Vector3d relative_origin_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d relative_velocity_mps = Eigen::Vector3d::Zero();
  double length_m = 3.048, semi_span_m = 1.829;
  double cg_fraction = 0.37;  ///< CG behind the nose as a fraction of the length
  double converged_w_m2 = 1.0;
  std::optional<double> t_converged_s;
  // From w.csv when present.
  std::vector<double> w_t_s;
  std::vector<Eigen::Vector3d> w_m2;
  std::vector<int> pi_iterations;  ///< per w.csv row, when the column is present
  std::vector<char> pi_converged;
  std::vector<double> pi_delta_chi;
  std::vector<double> pi_hjb_residual;
  bool has_dv = false;             ///< trajectory.csv has the dv*_raw/cmd columns
  bool has_wind = false;           ///< trajectory.csv has the wind_* columns
  bool has_safety = false;         ///< trajectory.csv has safety_change_mps
  double conflict_distance_m = 7.0;  ///< pairs closer are conflicts: summary.json safety.min_distance_m, else 7 m
  bool has_pi = false;             ///< w.csv has the pi_* columns
  std::optional<RunSummary> summary;  ///< summary.json, when present (validated)

  int leader_index() const;
  std::vector<bool> leader_flags() const;  ///< per UAV in uavs order: true for the leader
};

/// trajectory.csv alone. Throws RunFolderError for a bad file, std::runtime_error
/// when it cannot be read.
RunData LoadTrajectoryCsv(const std::filesystem::path& csv);
/// trajectory.csv plus, when present, summary.json and w.csv.
RunData LoadRunFolder(const std::filesystem::path& dir);

/// Position relative to the frame moving at the cruise velocity:
/// p - (relative_origin_m + t relative_velocity_mps).
Eigen::Vector3d RelativePosition(const RunData& run, const Eigen::Vector3d& p_m, double t_s);

/// Linear interpolation in time (angles unwrapped), clamped to the track's span.
TrackSample SampleAt(const UavTrack& track, double t_s);
/// w at t (linear; zero vector when the run has no w.csv).
Eigen::Vector3d WAt(const RunData& run, double t_s);

}  // namespace uavform::run
