#pragma once
/// @file run_writer.hpp
/// Writes a run folder (schema.hpp) while the run is going: every sample is
/// formatted (std::to_chars, shortest round-trip text) and streamed through
/// a fixed buffer to temporary files beside trajectory.csv and w.csv, so the
/// memory used does not grow with the run's length. The formatting happens
/// on kFormatThreads threads of the writer's own (fewer on a one-core
/// machine), a few batches behind the simulation: at most kBatchesInFlight
/// batches of kBatchTimes output times are held, each batch is formatted
/// into its own text by whichever thread is free, and the texts are written
/// in the order of the batches, so the files are the same bytes as if they
/// were written in line by one thread.
///
/// Nothing under a final name changes until Commit(): then both CSVs are
/// completed and synced, the old summary.json is removed (its presence marks
/// a complete folder), the CSVs are renamed into place and the new
/// summary.json is written last. Commits into one folder take the folder's
/// flock(2) in turn, so runs committing at once never mix their files: the
/// last one leaves its three. A writer destroyed without Commit() (an
/// exception, an interruption) removes its temporary files and leaves the
/// folder as it was (a folder it created, still empty, is removed again).

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "run/run_data.hpp"

namespace uavform::io {
class StreamingFile;
}

namespace uavform::run {

class RunFolderWriter {
 public:
  static constexpr size_t kBatchTimes = 64;
  static constexpr size_t kBatchesInFlight = 8;
  /// std::to_chars writes about 315 MB/s of CSV text on one core of the
  /// reference machine (README, Performance): two threads keep the writer
  /// ahead of the disk and of any simulation.
  static constexpr unsigned kFormatThreads = 2;

  /// Creates dir if needed and opens the temporary files. uavs: each UAV's
  /// id and role, in the order of every Append(). Throws std::runtime_error
  /// naming `who`, the folder or file and the system's reason.
  RunFolderWriter(const std::filesystem::path& dir, std::vector<UavRole> uavs, std::string who = "RunFolderWriter");
  ~RunFolderWriter();
  RunFolderWriter(const RunFolderWriter&) = delete;
  RunFolderWriter& operator=(const RunFolderWriter&) = delete;

  /// One output time: per_uav[u] is UAV u (its t_s is ignored; t_s is used).
  /// Throws the writer thread's error (e.g. "No space left on device") at
  /// the first call after it happened.
  void Append(double t_s, std::span<const TrackSample> per_uav, const WSample& w);

  /// Completes the folder with summary_json (the text of summary.json).
  void Commit(const std::string& summary_json);

  const std::filesystem::path& dir() const { return dir_; }
  long rows() const { return rows_; }

 private:
  struct Batch;
  struct Worker;
  void Submit();
  void Work();
  void Format(Batch& b) const;

  std::filesystem::path dir_;
  std::vector<UavRole> uavs_;
  std::string who_;
  std::unique_ptr<io::StreamingFile> traj_, w_;
  std::unique_ptr<Batch> current_;
  std::unique_ptr<Worker> worker_;
  std::vector<std::filesystem::path> created_dirs_;  ///< folders it created, deepest first: an abandoned writer removes those still empty
  long rows_ = 0;
  bool committed_ = false;
};

/// Writes a whole run held in memory (tests, converters from other tools):
/// the samples of every UAV must share their times.
void WriteRunFolder(const std::filesystem::path& dir, const RunData& run, const std::string& summary_json);

/// s with every byte that is not valid UTF-8 replaced by the text "\xHH", so
/// that file names and other system strings can go into JSON as data.
std::string ValidUtf8(std::string_view s);

}  // namespace uavform::run
