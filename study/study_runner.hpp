#pragma once
/// @file study_runner.hpp
/// Runs a study's variants in one process on a thread pool, and merges
/// shards into the study's results (docs/studies.md).
///
/// A study folder DIR holds:
///  - study.resolved.json: the resolved study (study_spec.hpp), written by
///    every run of it; a run into a folder of another study is refused;
///  - shards/K-of-N.csv, K-of-N.timings.csv, K-of-N.json: rows appended as
///    variants finish (a killed run leaves every finished row readable; a
///    torn last line is dropped by --resume), wall times, and the shard's
///    study hash;
///  - after the merge: results.csv (sorted by index, the same bytes whatever
///    the sharding or threads), timings.csv, study.json (the resolved study
///    and its aggregates), runs/<index>/ for the kept variants.
/// Only the variants running now are in memory; no trajectory is kept. The
/// merge streams the shards (study/index_ordered_lines.hpp): it holds one
/// row per shard, the two quantile columns and, for a shard written out of
/// order, 16 bytes a row; never the table (docs/studies.md, Scale).

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "study/results_table.hpp"
#include "study/aggregates.hpp"
#include "study/study_spec.hpp"

namespace uavform::study {

struct StudyRunOptions {
  std::filesystem::path out_dir;
  int jobs = 0;  ///< threads; 0 = every core
  int shard_index = 0, shard_count = 1;
  bool resume = false;                ///< skip variants already in the results or the shard file
  std::optional<long> keep;           ///< overrides the study's keep
  std::vector<std::string> command_line;  ///< recorded in the kept runs' summary.json
  /// Called after each variant (from the worker threads, serialised).
  std::function<void(long done, long total)> progress;
  /// Polled between variants and during each simulation; when it returns
  /// true the run stops (finished rows stay) and RunStudy throws what
  /// `stop_error` makes.
  std::function<bool()> should_stop;
  std::function<std::exception_ptr()> stop_error;
};

struct MergeOptions {
  std::optional<long> keep;  ///< default: the largest keep the shards recorded
  /// The rankings keep saves; default: the folder's study.resolved.json
  /// (written by the last shard to start).
  std::optional<std::vector<std::string>> keep_by;
  std::vector<std::string> command_line;
  /// Called every few thousand rows merged (and after the last), with the
  /// rows so far and the study's variant count.
  std::function<void(long merged, long variants)> progress;
};

/// What a merge found. The rows themselves are in results.csv: a merge holds
/// one row per shard in memory, not the table (study/index_ordered_lines.hpp).
struct MergeReport {
  long variants = 0;
  long timed = 0;  ///< variants with a line in timings.csv (fewer: a shard's timings file is missing or short)
  StudyAggregates aggregates;
  std::vector<long> kept;  ///< indices written under runs/
};

struct StudyRunReport {
  long in_shard = 0;   ///< variants of this shard
  long skipped = 0;    ///< already done (--resume)
  long ran = 0;        ///< run now
  double wall_s = 0;
  double simulate_s = 0, make_s = 0, write_s = 0;  ///< thread time
  std::filesystem::path shard_csv;
  bool merged = false;  ///< the whole study ran here and was merged
  std::optional<MergeReport> merge;  ///< then, what the merge found
};

/// Runs the variants with index ≡ shard_index (mod shard_count). With one
/// shard, merges at the end. Throws StudyError for a folder of another
/// study, std::runtime_error for files that cannot be written.
StudyRunReport RunStudy(const StudySpec& spec, const StudyRunOptions& options);

/// Combines every shard of the study in dir into results.csv, timings.csv
/// and study.json, and writes the kept run folders. A previous merge of the
/// study in dir fills in the variants no shard has (its shards may have been
/// removed). Throws StudyError (exit 2) naming the missing variants, or a
/// shard of another study.
MergeReport MergeStudy(const std::filesystem::path& dir, const MergeOptions& options = {});

/// The study stored in dir (study.resolved.json). Throws StudyError.
StudySpec LoadStudyFolder(const std::filesystem::path& dir);

/// One variant's outcome, computed as `uavform simulate` of its scene would.
study::VariantRow RunVariant(long index, const std::vector<double>& varied, const std::string& scene_toml,
                           const std::string& problem, const std::function<void(double)>& progress = {});

/// The kept variants of a table (KeptSelection, study/rankings.hpp).
std::vector<long> SelectKept(const study::ResultsTable& table, long keep, const std::vector<std::string>& keep_by);

}  // namespace uavform::study
