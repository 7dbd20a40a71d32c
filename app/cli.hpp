#pragma once
/// @file cli.hpp
/// What the uavform subcommands share: exit codes, the bad-input error, and
/// the calls one command makes into another (`run` is simulate, render and
/// figures in a row; `render` and `figures` simulate a scene first).
///
/// Exit codes: 0 success; 1 run-time failure (cannot write output, bad mesh,
/// missing ffmpeg); 2 bad input (command line, scene file, run folder);
/// 3 the simulation stopped early (a UAV left the flight envelope or CVODE
/// failed; its files are still written); 128 + the signal (130, 143) when
/// SIGINT or SIGTERM stopped the command (io/interrupt.hpp).

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <optional>
#include <string_view>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "app/exit_status.hpp"
#include "io/bad_input.hpp"
#include "sim/scenario.hpp"

namespace uavform::app {


/// A mistake in the command line or an input file; exit 2 (io/bad_input.hpp).
using ::uavform::BadInput;

/// A subcommand: its CLI11 parser and what to do once it has parsed.
struct Command {
  CLI::App* parser = nullptr;
  std::function<int()> run;
};

/// The command line uavform was started with (recorded in summary.json).
void SetCommandLine(int argc, char** argv);
const std::vector<std::string>& CommandLine();

/// The built-in paper scene when scene is empty; else the file, or, when no
/// file has that name and it has no '/' or extension, the shipped scene of
/// that name (compiled in: paper_hexagon, vee_nine, ...). Throws SceneError.
Scenario LoadScenario(const std::optional<std::string>& scene);

/// Simulates and writes the run folder; returns the exit code (0 or
/// kExitStoppedEarly). dir_out receives the folder written.
int Simulate(const std::optional<std::string>& scene, const std::optional<std::string>& out,
             std::filesystem::path* dir_out = nullptr);

/// True when p is a folder holding trajectory.csv.
bool IsRunFolder(const std::string& p);

/// A run folder as given, or a scene simulated into one (into `out`, or
/// out/<scene name>/); returns Simulate's exit code (0 for a folder).
int ToRunFolder(const std::string& target, const std::optional<std::string>& out, std::filesystem::path& run_dir);

/// The exit code of a command that simulated first and then succeeded: the
/// simulation's own code (kExitStoppedEarly when it stopped early).
inline int Combine(int simulate_code, int command_code) { return command_code != 0 ? command_code : simulate_code; }

/// A number option's check, where CLI::Range would let NaN (which compares
/// false with every bound) and infinities through: finite and in [lo, hi];
/// hi = the largest double reads ">= lo" in the message.
CLI::Validator FiniteIn(double lo, double hi);
/// A finite decimal number that is the whole text (no sign but '-', no
/// space, no hex; one that underflows or overflows is none), or nothing.
std::optional<double> ParseFiniteDecimal(std::string_view text);

Command AddSimulateCommand(CLI::App& app);
Command AddRenderCommand(CLI::App& app);
Command AddRunCommand(CLI::App& app);
Command AddFiguresCommand(CLI::App& app);
Command AddCompareCommand(CLI::App& app);
Command AddSnapshotCommand(CLI::App& app);
Command AddStudyCommand(CLI::App& app);

}  // namespace uavform::app
