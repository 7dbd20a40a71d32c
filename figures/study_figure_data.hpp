#pragma once
/// @file study_figure_data.hpp
/// The data of a study's figures, built from its folder (results.csv read
/// through run/results_table.hpp, what was varied from study.json) with no
/// plotting library involved, so that every plotted array can be tested
/// against results.csv. figure_plot.hpp draws them (docs/studies.md lists
/// the figures).
///
/// Shares are of the variants that ran (status other than invalid), as in
/// study.json; medians and quartiles of t_converged are type-7 quantiles
/// (study/aggregates.hpp) over the variants that ran, one that did not
/// converge counting as never (+infinity), so that a value where few
/// converged cannot look fast; intervals of a share are Wilson score 95 %
/// intervals.
///
/// Binning of a varied value against which the share converged and the
/// median t_converged are drawn:
///  - a grid key's column, or any column with at most kMaxPerValue distinct
///    values: one point per value;
///  - otherwise equal-count bins: the variants that ran, sorted by the value,
///    cut into kBins(n) = clamp(n / kMinPerBin, 1, kMaxBins) runs of equal
///    length (boundaries at floor(b n / bins)), each boundary moved up past
///    equal values so that a value is never split between two bins; a bin is
///    drawn at the median of its values.
///  - a column that takes one value only is not drawn.
/// Histograms have equal-width bins [a, b) with edges on whole multiples of
/// a 1, 2 or 5 × 10^k width: the width whose number of bins is closest to
/// clamp(ceil(sqrt(n)), 5, 30) for n values (the narrower on a tie).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "figures/figure_data.hpp"
#include "study/results_table.hpp"

namespace uavform::figures {

inline constexpr int kMaxPerValue = 12;
inline constexpr int kMinPerBin = 20;
inline constexpr int kMaxBins = 10;
/// Most grid points that get a series of their own in the figures of the other keys.
inline constexpr int kMaxGridSeries = 6;
/// Most points a scatter plot draws one by one; above, it draws how many
/// fall in each of kDensityCellsX x kDensityCellsY equal cells over the
/// points' range (DensitySeries), so drawing does not grow with the study.
inline constexpr int kMaxScatterPoints = 5000;
inline constexpr int kDensityCellsX = 60, kDensityCellsY = 40;

/// One grid key of the study (study.json "grid"): its values, as labels.
struct StudyGridAxis {
  std::string key;                 ///< dotted path
  std::string axis_label;          ///< key, or key[c] when one component of a 3-vector varies
  std::vector<std::string> labels; ///< one per value, in grid order ("%g", or [x, y, z]; a categorical key's names)
  /// A string or boolean key (study.json gives its "labels"): its results
  /// column holds the place of the value, 0 to labels.size() - 1.
  bool categorical = false;
};

/// How one results.csv column was varied.
struct StudyColumn {
  std::string name;       ///< the column, e.g. "uav[s1].position_m[0]"
  std::string key;        ///< the study key it comes from, e.g. "uav.position_m", "cloud.n_uav"
  bool grid = false;      ///< from [grid]: drawn per value
  bool log_scale = false; ///< spread over decades (log_uniform; positive grid values a factor >= 10 apart): log x axis
};

/// One variant as the figures and the report need it, a third of a
/// study::VariantRow (152 bytes and its varied values): its outcome, the
/// reason it stopped or is invalid, and its varied values (in the table's
/// StudyRows::varied). The field names are VariantRow's.
struct StudyRow {
  long index = 0;
  const double* varied = nullptr;  ///< StudyRows::varied_columns.size() values
  std::string_view status;         ///< completed, envelope_exit, integrator_failure or invalid (static text)
  bool converged = false;
  std::optional<double> t_converged_s, w_final_max_m2, min_separation_m, input_saturation_fraction, start_separation_m;
  std::string message;
};

/// A study's results as the figures hold them: the rows, and every row's
/// varied values in one array. Moved, not copied (the rows point into it).
class StudyRows {
 public:
  StudyRows() = default;
  StudyRows(StudyRows&&) = default;
  StudyRows& operator=(StudyRows&&) = default;
  StudyRows(const StudyRows&) = delete;
  StudyRows& operator=(const StudyRows&) = delete;
  /// results.csv read one row at a time (study::ForEachResult's checks and errors).
  static StudyRows Read(const std::filesystem::path& csv);

  std::vector<std::string> varied_columns;
  std::vector<StudyRow> rows;

 private:
  void Add(const study::VariantRow& r);
  void Finish();  ///< points each row at its varied values
  std::vector<double> varied_;
};

/// A merged study folder, as the figures and the report need it.
struct StudyFolderData {
  std::filesystem::path dir;
  std::string name, description, source, base, base_source;
  long samples = 1;
  std::uint64_t seed = 0;
  long variants = 0;
  double wing_span_m = 0;
  bool common_draws = false;             ///< sample d drew alike at every grid point
  std::vector<long> kept;                ///< study.json "kept": run folders under runs/
  std::vector<StudyGridAxis> grid;       ///< in study order (the last varies fastest)
  std::vector<StudyColumn> columns;      ///< one per table.varied_columns
  StudyRows table;
  std::string study_json;                ///< study.json's text
};

/// Reads DIR/study.json and DIR/results.csv. Throws study::ResultsError
/// ("FILE:LINE: COLUMN: reason") for a bad results.csv and
/// std::runtime_error naming the file for a missing or unreadable study.json.
StudyFolderData LoadStudyFolderData(const std::filesystem::path& dir);

/// Grid value index of each grid key for variant index (the last key varies fastest).
std::vector<size_t> GridValueIndices(const StudyFolderData& s, long index);
/// "key = value, key = value" of grid point g, each key by the last part of its path ("c = 0.2, d = 0.4").
std::string GridPointLabel(const StudyFolderData& s, size_t g);

/// The empirical CDF of t_converged_s as a staircase: x = the distinct
/// values, sorted, with the first repeated; y = 0, then the percentage of
/// the variants that ran converged at or before each value. Empty if none.
/// Above kMaxScatterPoints values, a step is kept only where x has moved a
/// kMaxScatterPoints-th of the range since the last kept (and the last).
Series EcdfSeries(const StudyRows& table);

/// A 2-D density of the points (x[k], y[k]) as markers at the centres of the
/// kDensityCellsX x kDensityCellsY cells that hold any: one series per
/// decade of the count that some cell has (1-9, 10-99, ... per cell),
/// lighter to darker, named by it ("10-99 per cell"). A
/// point on the upper edge counts in the last cell.
std::vector<Series> DensitySeries(const std::vector<double>& x, const std::vector<double>& y);

/// A histogram's bins (see the file comment).
struct Histogram {
  std::vector<double> edges;  ///< n + 1, increasing, equally spaced
  std::vector<long> counts;   ///< n; value v is in bin k when edges[k] <= v < edges[k + 1]
};
Histogram MakeHistogram(const std::vector<double>& values);

/// One point of a share/median figure: the variants that ran with that value
/// (or in that bin).
struct KeyBin {
  double x = 0;           ///< the value, or the median of the bin's values
  double lo = 0, hi = 0;  ///< the smallest and largest value in the bin
  long ran = 0, converged = 0;
  double share = 0, share_lo = 0, share_hi = 0;                 ///< converged / ran and its Wilson 95 % interval
  /// Quantiles of t_converged over the variants that ran, one that did not
  /// converge counting as never: none where never (the median: fewer than
  /// about half converged).
  std::optional<double> t_median_s, t_q25_s, t_q75_s;
  long with_separation = 0, below_wing_span = 0;                ///< variants with a min_separation_m; of them, closer than the span
  std::optional<double> min_separation_m;                       ///< the smallest of the bin
  double below_share = 0, below_lo = 0, below_hi = 0;           ///< below_wing_span / with_separation and its Wilson interval
};
/// The points of column c of the table (an index into varied_columns);
/// wing_span_m: the separation counted as "below span".
std::vector<KeyBin> BinByColumn(const StudyRows& table, size_t c, bool per_value, double wing_span_m);
/// The same over some of a table's rows.
std::vector<KeyBin> BinByColumn(const std::vector<const StudyRow*>& rows, size_t c, bool per_value, double wing_span_m);
/// Whether column c is drawn per value: a grid column, or at most kMaxPerValue distinct values.
bool PerValue(const StudyRows& table, size_t c, bool grid);

/// One cell of a heat map over two grid keys (a, b): the variants at value
/// i of a and value j of b, over every value of the other keys.
struct HeatCell {
  long ran = 0, converged = 0;
  std::optional<double> t_median_s;          ///< over the converged
  /// The median over the variants that ran, one that did not converge
  /// counting as never (+infinity): none when that median is never (fewer
  /// than about half converged), so a cell where 3 of 8 converged cannot
  /// look fast. What heat_t_converged colours.
  std::optional<double> t_median_all_s;
  std::optional<double> saturation_median;   ///< input_saturation_fraction over the ran
  std::optional<double> min_separation_m;    ///< the smallest over the ran
  long below_wing_span = 0;
  long with_separation = 0;                  ///< variants with a min_separation_m
};
/// cells[j * n_a + i]
std::vector<HeatCell> HeatCells(const StudyFolderData& s, size_t a, size_t b);

/// File-stem form of a column name: "uav[s1].position_m[0]" -> "uav_s1.position_m_0".
std::string ColumnStem(const std::string& column);

/// Every figure of the study:
///   t_converged_ecdf, t_converged_hist        (when a variant converged)
///   min_separation_hist                       (the wing span marked)
///   min_separation_vs_t_converged             (the converged variants; binned above kMaxScatterPoints)
///   heat_t_converged_<a>_x_<b>, heat_saturation_<a>_x_<b>, heat_min_separation_<a>_x_<b>
///                                             for each pair of grid keys with more than one value each
///   by_<column>                               share converged (Wilson 95 %) and median t_converged (25-75 %)
///                                             against each varied column that takes more than one value
///                                             (and is not equal to an earlier component of its key in every row):
///                                             grid columns, the other columns, then per-UAV columns; a
///                                             column not of the grid gets one series per grid point when
///                                             the grid has 2 to kMaxGridSeries points; a categorical grid
///                                             key's x axis names its values (Panel::x_ticks); the median
///                                             panel notes "no variant converged" when it has no point
std::vector<Figure> BuildStudyFigures(const StudyFolderData& s);

}  // namespace uavform::figures
