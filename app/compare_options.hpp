#pragma once
/// @file compare_options.hpp
/// What `compare` and `snapshot` share: the tolerance options, the default
/// of --jobs, and writing the HTML report and the JUnit file of a folder
/// comparison (verify/snapshot_report.hpp, verify/junit.hpp).

#include <CLI/CLI.hpp>

#include <optional>
#include <vector>
#include <string>

#include "verify/folder_compare.hpp"
#include "verify/image_compare.hpp"
#include "verify/snapshot_report.hpp"

namespace uavform::app {

/// --tolerance (0..255), --min-pass (0..1), --max-mean (>= 0).
void AddToleranceOptions(CLI::App* c, verify::CompareTolerance& tol);

/// The number of CPUs (at least 1).
int DefaultJobs();

/// Writes REPORT/index.html and the JUnit file when asked for; the JUnit
/// file names the report's difference images as attachments. Throws
/// std::runtime_error when a file cannot be written (exit 1).
void WriteComparisonOutputs(const verify::FolderComparison& cmp, const verify::ReportText& text,
                            const std::optional<std::string>& report, const std::optional<std::string>& junit,
                            const std::string& suite);

}  // namespace uavform::app
