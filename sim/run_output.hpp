#pragma once
/// @file run_output.hpp
/// A simulation written as a run folder (trajectory.csv, w.csv,
/// summary.json; schema in run/schema.hpp and docs/output-format.md). The
/// samples are streamed to disk as the run goes (run/run_writer.hpp), so the
/// memory used does not grow with the run's length; nothing under a final
/// name changes until the run is over and its summary is built.

#include <filesystem>
#include <string>
#include <vector>

#include "run/run_summary.hpp"
#include "sim/closed_loop.hpp"
#include "sim/scenario.hpp"

namespace uavform {

/// Runs s and writes the run folder dir. command_line, when given, is
/// recorded in summary.json ("command") so the report can say how to
/// reproduce the run. Throws std::invalid_argument for an inconsistent
/// scenario and std::runtime_error naming the file and the system's reason
/// if anything cannot be written; the folder is then left as it was.
SimulationResult SimulateToFolder(const std::filesystem::path& dir, const Scenario& s, const ProgressFn& progress = {},
                                  const std::vector<std::string>& command_line = {});

/// summary.json of a finished run, typed (run/run_summary.hpp).
run::RunSummary MakeRunSummary(const Scenario& s, const SimulationResult& r, const std::vector<std::string>& command_line = {});

/// The text of summary.json for a finished run (UTF-8 whatever the bytes of
/// file names in the scene: invalid bytes are written as "\xHH").
std::string SummaryJson(const Scenario& s, const SimulationResult& r, const std::vector<std::string>& command_line = {});

/// A finished run, held in memory, written as a run folder (tests, benchmarks).
void WriteRunOutputs(const std::filesystem::path& dir, const Scenario& s, const SimulationResult& r,
                     const SampleRecorder& samples);

}  // namespace uavform
