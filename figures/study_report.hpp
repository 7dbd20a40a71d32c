#pragma once
/// @file study_report.hpp
/// A merged study's figures (DIR/figures/, study_figure_data.hpp) and its
/// report, DIR/report.md and a self-contained DIR/report.html (images
/// referenced relatively, nothing external): what was varied, the
/// aggregates of study.json, a table per grid point, the figures, and the
/// slowest or failed, the fastest and the closest-approach variants with
/// the command that renders each.

#include <filesystem>
#include <string>
#include <vector>

#include "figures/figure_plot.hpp"
#include "figures/study_figure_data.hpp"

namespace uavform::figures {

/// Variants listed in each of the report's worst / best / closest lists.
inline constexpr int kReportListed = 5;

/// The command that renders variant `index` of the study in dir: `uavform
/// render DIR/runs/<index>` when its run folder was kept, else `uavform study
/// scene DIR INDEX --out v<INDEX>.toml && uavform run v<INDEX>.toml`.
std::string RenderCommand(const StudyFolderData& s, long index);

/// The report's lists: slowest or failed first (study::SlowestFirst), fastest
/// (study::FastestFirst), the smallest min_separation_m (ties by index), and
/// the variants whose scene was invalid (by index, with the reason);
/// kReportListed of each at most.
struct StudyLists {
  std::vector<const StudyRow*> worst, best, closest, invalid;
};
StudyLists ReportLists(const StudyRows& table);

/// Writes report.md and report.html into s.dir; figure_files are relative
/// to it ("figures/t_converged_ecdf.png").
void WriteStudyReport(const StudyFolderData& s, const std::vector<std::string>& figure_files);

struct StudyFiguresReport {
  std::vector<std::filesystem::path> files;  ///< the figures, then report.md and report.html
  double wall_s = 0;
};

/// Reads the merged study in dir (everything before anything is written),
/// draws every figure into dir/figures/ and writes the report.
StudyFiguresReport WriteStudyFigures(const std::filesystem::path& dir,
                                     const std::vector<Format>& formats = {Format::kPng, Format::kSvg},
                                     const PlotOptions& plot = {});

}  // namespace uavform::figures
