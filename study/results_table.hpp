#pragma once
/// @file results_table.hpp
/// The results table of a study (results.csv, and the shard files it is
/// merged from): one row per variant, sorted by index in results.csv.
///
/// Columns: index, one column per varied key (named by the study), then
/// kResultColumns. Numbers are the shortest round-trip text; a value that
/// does not apply (an invalid variant's outcomes, t_converged_s of a
/// variant that never converged) is an empty field. Text fields are quoted
/// (RFC 4180) when they hold a comma or a quote; a line break in one is
/// written as a space, so that a row is one line. Nothing that
/// changes from run to run (wall time, host, date) is in it, so one study
/// gives the same bytes everywhere.

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/bad_input.hpp"

namespace uavform::io {
class StreamingFile;
}
namespace uavform::run {
class LineReader;
}

namespace uavform::study {

/// A results table that is not what it should be (bad input: exit 2).
/// what() is one line, "FILE:LINE: COLUMN: reason".
class ResultsError : public BadInput {
 public:
  using BadInput::BadInput;
};

inline constexpr std::array<std::string_view, 19> kResultColumns = {
    "status",           "converged",         "t_converged_s",        "w_final_max_m2",
    "min_separation_m", "min_separation_t_s", "input_saturation_fraction", "assignment_cost_m",
    "optimal_assignment_cost_m", "leader",   "pi_iterations_mean",   "pi_iterations_max",
    "pi_unconverged_calls",      "message",  "min_separation_uav_a", "min_separation_uav_b", "start_separation_m",
    "safety_active_fraction",    "safety_infeasible_samples"};

/// The outcome of one variant.
struct VariantRow {
  long index = 0;
  std::vector<double> varied;  ///< one per varied column
  std::string status;          ///< completed, envelope_exit, integrator_failure or invalid
  bool converged = false;
  std::optional<double> t_converged_s;
  std::optional<double> w_final_max_m2, min_separation_m, min_separation_t_s, input_saturation_fraction;
  std::optional<double> assignment_cost_m, optimal_assignment_cost_m;
  std::string leader;  ///< empty for an invalid variant
  std::optional<double> pi_iterations_mean;
  std::optional<long long> pi_iterations_max, pi_unconverged_calls;
  std::string message;  ///< why it stopped early or is invalid; empty otherwise
  std::string min_separation_uav_a, min_separation_uav_b;  ///< the two UAVs that came closest; empty for an invalid variant
  std::optional<double> start_separation_m;  ///< the closest pair at t = 0
  std::optional<double> safety_active_fraction;
  std::optional<long long> safety_infeasible_samples;
};

struct ResultsTable {
  std::vector<std::string> varied_columns;
  std::vector<VariantRow> rows;
};

/// The header line (with '\n').
std::string ResultsHeader(const std::vector<std::string>& varied_columns);
/// Appends one row (with '\n') to out.
void AppendResultRow(std::string& out, const VariantRow& row);

/// The varied columns named by a results header line (line 1 of csv);
/// ResultsError "FILE:1: header: ..." for a line that is not one.
std::vector<std::string> ParseResultsHeader(std::string_view line, const std::filesystem::path& csv);
/// Parses the row `line` of a table with those varied columns into row,
/// checking every field (ResultsError "FILE:LINE: COLUMN: reason", the line
/// number from `in`, which read the line). fields is scratch space.
void ParseResultRow(std::string_view line, const std::vector<std::string>& varied_columns, run::LineReader& in,
                    std::vector<std::string>& fields, VariantRow& row);

/// Reads a results or shard file, checking every field (ResultsError
/// "FILE:LINE: COLUMN: reason"). With allow_torn_tail, a last line without
/// its '\n' (a study killed while writing it) is ignored instead of an error.
ResultsTable ReadResults(const std::filesystem::path& csv, bool allow_torn_tail = false);
/// The same checks, one row at a time: calls each_row(row) for every row
/// (which may move from it) and returns the varied columns, holding one row
/// in memory.
std::vector<std::string> ForEachResult(const std::filesystem::path& csv, bool allow_torn_tail,
                                       const std::function<void(VariantRow&)>& each_row);

/// Writes the table atomically (io/atomic_write.hpp).
void WriteResults(const std::filesystem::path& csv, const ResultsTable& table);
/// The same text into f, not committed (for a caller that commits several
/// files together).
void WriteResults(io::StreamingFile& f, const ResultsTable& table);

}  // namespace uavform::study
