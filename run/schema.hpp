#pragma once
/// @file schema.hpp
/// The run folder's schema, defined once and used by the writer and the
/// reader (docs/output-format.md describes it for people):
///  - trajectory.csv: one row per UAV per output time, rows of one time
///    together, times increasing;
///  - w.csv: one row per output time;
///  - summary.json: written last; its presence marks a complete folder.
/// Columns may be added at the end, never renamed.

#include <array>
#include <string>
#include <string_view>

namespace uavform::run {

inline constexpr std::string_view kTrajectoryFile = "trajectory.csv";
inline constexpr std::string_view kWFile = "w.csv";
inline constexpr std::string_view kSummaryFile = "summary.json";

/// Columns of trajectory.csv, in file order.
enum TrajectoryColumn : int {
  kTrajT, kTrajUav, kTrajRole, kTrajSlot,
  kTrajX, kTrajY, kTrajZ, kTrajV, kTrajGamma, kTrajPsi,
  kTrajThrust, kTrajAlpha, kTrajSigma,
  kTrajDvxRaw, kTrajDvyRaw, kTrajDvzRaw, kTrajDvxCmd, kTrajDvyCmd, kTrajDvzCmd,
  kTrajWindX, kTrajWindY, kTrajWindZ, kTrajSafetyChange,
  kTrajectoryColumnCount
};
inline constexpr std::array<std::string_view, kTrajectoryColumnCount> kTrajectoryColumns = {
    "t_s",       "uav",      "role",      "slot",        "x_m",         "y_m",         "z_m",
    "V_mps",     "gamma_rad", "psi_rad",  "thrust_N",    "alpha_rad",   "sigma_rad",   "dvx_raw_mps",
    "dvy_raw_mps", "dvz_raw_mps", "dvx_cmd_mps", "dvy_cmd_mps", "dvz_cmd_mps", "wind_x_mps", "wind_y_mps", "wind_z_mps",
    "safety_change_mps"};
/// Columns a reader needs; the Algorithm 1 commands (dv*) are optional, all
/// six or none, and so is the air's velocity at the UAV (wind_*, inertial:
/// steady, shear, turbulence and gusts together), all three or none, and
/// safety_change_mps: how far the safety filter moved the command, |dv_cmd -
/// the limited method command| (0 without the filter).
inline constexpr int kTrajectoryRequiredColumns = kTrajSigma + 1;

/// Columns of w.csv, in file order.
enum WColumn : int {
  kWT, kWX, kWY, kWZ, kWPiIterations, kWPiConverged, kWPiDeltaChi, kWPiHjbResidual, kWColumnCount
};
inline constexpr std::array<std::string_view, kWColumnCount> kWColumns = {
    "t_s", "wx_m2", "wy_m2", "wz_m2", "pi_iterations", "pi_converged", "pi_delta_chi", "pi_hjb_residual"};
/// Columns a reader needs; the Algorithm 1 diagnostics are optional.
inline constexpr int kWRequiredColumns = kWZ + 1;

/// Who a UAV is in the formation.
struct UavRole {
  std::string id;
  bool leader = false;
  int slot = 0;  ///< 0 for the leader, 1..M for followers
};

/// The header line (without newline) of a column list.
template <size_t N>
std::string HeaderLine(const std::array<std::string_view, N>& columns) {
  std::string h;
  for (size_t i = 0; i < N; ++i) {
    if (i) h += ',';
    h += columns[i];
  }
  return h;
}

/// Ranges a reader accepts (a run folder is input: a value outside them is
/// an error naming the file, line and column, never a broken picture).
/// They are wide enough for any flight the scene ranges allow.
inline constexpr double kMaxAbsPosition_m = 1e8;
inline constexpr double kMaxAbsTime_s = 1e9;
inline constexpr double kMaxSpeed_mps = 1e5;
inline constexpr double kMaxAbsHeading_rad = 1e6;   ///< unwrapped headings grow in turns
inline constexpr double kMaxAbsAngle_rad = 7.0;     ///< gamma, alpha, sigma: within one turn
inline constexpr double kMaxAbsThrust_N = 1e8;
inline constexpr double kMaxAbsCommand_mps = 1e300;  ///< Algorithm 1's raw output: any finite number (far-apart UAVs ask for 1e20 m/s)
inline constexpr double kMaxW_m2 = 1e30;

/// A UAV id as run folders hold it: 1 to 64 bytes of valid UTF-8 without
/// control characters, commas or double quotes (a CSV field and a JSON key
/// as they are, a legend label PLplot can draw). Scenes are held to it too.
bool IsUavId(std::string_view id);
inline constexpr const char* kUavIdRule = "1 to 64 bytes of UTF-8 without control characters, commas or quotes";

}  // namespace uavform::run
