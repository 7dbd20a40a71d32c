#pragma once
/// @file figure_data.hpp
/// The data of uavform's figures, extracted from a run folder with no
/// plotting library involved, so that every plotted array can be tested
/// against the CSV it came from. figure_plot.hpp draws them with PLplot.
///
/// Figures (numbers are the paper's, Zhu & Wu, Drones 2025, 9(6), 439):
///   fig03_w                w_x, w_y, w_z (log), varsigma_2 and the convergence time
///   fig06_leader_position  leader's x, y, z in the relative-motion frame
///   fig07_followers_position  followers' x, y, z in that frame
///   fig08_leader_inputs    leader's T, alpha, sigma with limits and trim
///   fig09_followers_thrust, fig10_followers_alpha, fig11_followers_bank
///   separation             minimum distance between any two UAVs, minimum marked
///   pi_iterations          Algorithm 1 iterations per call (runs whose controller called it)
///   velocity_tracking      leader's dV: the controller's (raw), after the limiter, achieved
///   top_view               paths in the relative frame from start (open circle) to end (dot),
///                          each follower's slot at the end (open square) and its assignment line
///   wind                   the air's velocity at each UAV (runs in wind, turbulence or gusts)
///   safety                 the safety filter's change of each command, and the separation against D (runs with the filter)

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "run/run_data.hpp"

namespace uavform::figures {

enum class LineStyle { kSolid, kDashed, kDotted };

struct Series {
  std::string label;
  Eigen::Vector3f color{0, 0, 0};
  LineStyle style = LineStyle::kSolid;
  bool markers_only = false;  ///< draw symbols, not a line
  std::vector<double> x, y;
  /// Draw as a staircase: y[k] holds from x[k] to x[k + 1] (an ECDF).
  bool steps = false;
  /// Draw as a histogram: x holds the n + 1 bin edges, y the n counts; the
  /// outline is drawn and the bars are filled lightly.
  bool histogram = false;
  /// Error bars (or an interval) at each x, from y_lo[k] to y_hi[k]; empty: none.
  std::vector<double> y_lo{}, y_hi{};
  bool markers = false;  ///< also mark each point of a line
  /// The glyph (UTF-8) of a markers_only series' points, at symbol_scale
  /// times the text size; empty: a filled circle.
  std::string symbol{};
  double symbol_scale = 1.0;
};

/// A heat map over two categorical axes (a grid of a study): cell (i, j) is
/// x category i, y category j, coloured by its value on a colour bar.
struct HeatMap {
  std::vector<std::string> x_ticks, y_ticks;
  /// Row-major, y outer: values[j * x_ticks.size() + i]; NaN: no value (drawn grey).
  std::vector<double> values;
  std::vector<std::string> cell_text;  ///< drawn in each cell (same layout), may be empty
  std::string value_label;             ///< the colour bar's label
  /// The colour bar's range whatever the values (a share: 0 to 100 %); none: the values'.
  std::optional<std::pair<double, double>> range{};
};

/// A horizontal (y = value) or vertical (x = value) reference line.
struct RefLine {
  bool vertical = false;
  double value = 0;
  std::string label;
  Eigen::Vector3f color{0.4f, 0.4f, 0.4f};
  LineStyle style = LineStyle::kDashed;
  bool label_left = false;  ///< a horizontal line's label at the left end instead of the right
};

struct Panel {
  std::string y_label;
  bool log_y = false;
  bool equal_aspect = false;
  std::string x_label;  ///< empty: the figure's
  std::vector<Series> series;
  std::vector<RefLine> refs;
  std::optional<std::pair<double, double>> y_range;  ///< fixed range (clips)
  bool log_x = false;
  /// The y range exactly, whatever the data (e.g. [0, 1] for a share).
  std::optional<std::pair<double, double>> y_fixed;
  /// A heat map instead of series (the axes are its categories).
  std::optional<HeatMap> heat_map;
  /// A categorical x axis: category k sits at x = k and is named x_ticks[k]
  /// under the last panel, one tick each, instead of numbers. Empty: numbers.
  std::vector<std::string> x_ticks{};
  /// Text drawn in the middle of the panel (why it shows nothing, say). Empty: none.
  std::string note{};
  /// Draw the reference lines over the series instead of under them (a
  /// density that covers the plot).
  bool refs_on_top = false;
};

struct Figure {
  std::string name;   ///< file stem
  std::string title;
  std::string x_label;
  std::vector<Panel> panels;  ///< stacked vertically
  bool legend = true;
  /// The page's height against the usual 1500 x 1000 px (540 x 360 pt): a
  /// figure of four panels is taller, so that each keeps room for its label.
  double height_scale = 1.0;
};

/// Input limits and trim from summary.json (absent ones stay empty).
struct RunLimits {
  std::optional<double> thrust_min_N, thrust_max_N, alpha_min_deg, alpha_max_deg, bank_max_deg;
  std::optional<double> trim_thrust_N, trim_alpha_deg;
  std::optional<double> dv_max_mps;
};
RunLimits ReadLimits(const run::RunData& run);

/// Whether the run's controller called Algorithm 1: not when summary.json
/// records sng_calls = 0 or a controller other than "sng" (a baseline); a
/// run folder that records neither is taken to have called it.
bool CallsAlgorithm1(const run::RunData& run);

/// Every figure this run supports (those needing w.csv or the dV columns are
/// left out when the files lack them, pi_iterations when the run did not
/// call Algorithm 1). velocity_tracking's raw series is "Algorithm 1 (raw)",
/// or "<controller kind> (raw)" for a baseline.
std::vector<Figure> BuildFigures(const run::RunData& run);

/// Overlays run b on run a: b's series are dashed and labelled "(B)", a's "(A)".
std::vector<Figure> OverlayFigures(const std::vector<Figure>& a, const std::vector<Figure>& b);

/// Minimum distance between any two UAVs at each sample of the first UAV's
/// time grid (the UAVs share it in simulator output).
void SeparationSeries(const run::RunData& run, std::vector<double>& t_s, std::vector<double>& d_m);

/// A time span in which two UAVs were closer than the run's conflict
/// distance D (RunData::conflict_distance_m), from the output samples.
struct ConflictEvent {
  std::string a, b;         ///< the pair's ids, in trajectory.csv order
  double start_s = 0, end_s = 0;  ///< first and last sample closer than D
  double closest_m = 0, closest_t_s = 0;
};
/// Every conflict, ordered by start time (then pair).
std::vector<ConflictEvent> ConflictEvents(const run::RunData& run);

}  // namespace uavform::figures
