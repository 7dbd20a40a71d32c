#pragma once
/// @file run_output.hpp
/// Writes a run's files into a folder: trajectory.csv, w.csv, summary.json
/// (schema: docs/output-format.md). Each file is written to a temporary name
/// in the same folder and renamed into place, so a reader never sees a
/// truncated file under its final name.

#include <filesystem>
#include <string>

#include "sim/closed_loop.hpp"
#include "sim/scenario.hpp"

namespace uavform {

/// Header of trajectory.csv; columns may be added at the end, never renamed.
inline constexpr const char* kTrajectoryHeader =
    "t_s,uav,role,slot,x_m,y_m,z_m,V_mps,gamma_rad,psi_rad,thrust_N,alpha_rad,sigma_rad,"
    "dvx_raw_mps,dvy_raw_mps,dvz_raw_mps,dvx_cmd_mps,dvy_cmd_mps,dvz_cmd_mps";
/// Header of w.csv.
inline constexpr const char* kWHeader =
    "t_s,wx_m2,wy_m2,wz_m2,pi_iterations,pi_converged,pi_delta_chi,pi_hjb_residual";

/// Creates dir if needed and writes the three files. Throws std::runtime_error
/// naming the file and the system's reason if anything cannot be written.
void WriteRunOutputs(const std::filesystem::path& dir, const Scenario& s, const SimulationResult& r);

}  // namespace uavform
