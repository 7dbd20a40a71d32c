#pragma once
/// @file report.hpp
/// The run report: OUT/report.md and a self-contained OUT/report.html (no
/// server; images referenced relatively) with the scene, its deviations from
/// the paper's settings (the paper's keys of summary.json "settings", then
/// the controller when not the game, a steady wind, turbulence, gusts and
/// the safety filter when on), a table of this run against the paper's
/// printed results (Zhu & Wu, Drones 2025, 9(6), 439, Section 5) with a note
/// when this run flew a baseline or other air or the filter (the paper's
/// numbers are the game's in calm air), the figures and the command that
/// reproduces the run. A run of another scenario (IsPaperScenario) gets its
/// own numbers and its controller, air and filter, without the paper's.

#include <filesystem>
#include <string>
#include <vector>

#include "run/run_data.hpp"

namespace uavform::figures {

/// One row of the comparison table.
struct ReportRow {
  std::string quantity, paper, run, difference;
};

/// The comparison rows, from summary.json and w.csv (w at 40 s).
std::vector<ReportRow> CompareWithPaper(const run::RunData& run);

/// Whether the run flew the paper's scenario, whatever its settings: the
/// seven UAVs s1..s7 starting where Section 5 starts them and the six slots
/// of its hexagon (summary.json slots_m, when recorded), each within 1 mm. Only such a run
/// is compared with the paper's numbers (a report of any other scene gives
/// its own numbers alone, and `figures --compare` sets two runs side by side).
bool IsPaperScenario(const run::RunData& run);

/// Writes report.md and report.html into dir. figure_files are paths
/// relative to dir (e.g. "figures/fig03_w.png"); stills and videos (shown
/// with <video controls> and linked from the Markdown) likewise. The
/// "Reproduce" section prints the command line recorded in summary.json.
void WriteReport(const run::RunData& run, const std::filesystem::path& dir,
                 const std::vector<std::string>& figure_files, const std::vector<std::string>& stills,
                 const std::vector<std::string>& videos = {});

/// A scene setting (summary.json "settings") that differs between two runs.
struct SettingDifference {
  std::string key, a, b;
};
/// Every key of summary.json's "settings" whose value differs between a and
/// b, or that only one of them has, in key order; then the controller, the
/// wind, the turbulence, the gusts and the safety filter (as the run report
/// shows them, "(not set)" when not recorded) where they differ.
std::vector<SettingDifference> DifferingSettings(const run::RunData& a, const run::RunData& b);

/// Writes compare.md and compare.html into dir: the settings that differ
/// between runs A and B, both runs against the paper's printed results side
/// by side (the rows of CompareWithPaper; without the paper's column unless
/// both flew its scenario), and the overlaid figures. Both runs need summary.json.
void WriteComparisonReport(const run::RunData& a, const std::filesystem::path& a_dir, const run::RunData& b,
                           const std::filesystem::path& b_dir, const std::filesystem::path& dir,
                           const std::vector<std::string>& figure_files);

}  // namespace uavform::figures
