#pragma once
/// @file figures_job.hpp
/// `uavform figures`: every figure of a run folder into OUT/figures/, plus
/// OUT/report.md and OUT/report.html; with a second run (compare_dir), the
/// figures overlaid (A solid, B dashed) as OUT/figures/<name>_compare.<ext>
/// plus OUT/compare.md and OUT/compare.html instead.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "figures/figure_plot.hpp"

namespace uavform::figures {

struct FiguresJob {
  std::filesystem::path run_dir;
  std::filesystem::path out_dir;               ///< figures/ and the report go here
  std::vector<Format> formats{Format::kPng, Format::kSvg};
  std::optional<std::filesystem::path> compare_dir;  ///< run B for --compare
  PlotOptions plot;
};

struct FiguresReport {
  std::vector<std::filesystem::path> files;
  double wall_s = 0;
};

/// Reads everything first (so a bad run folder writes nothing), then plots.
FiguresReport RunFiguresJob(const FiguresJob& job);

}  // namespace uavform::figures
