#pragma once
/// @file figures_command.hpp
/// `uavform figures`, and the parts of it that `run` uses.

#include <filesystem>
#include <optional>
#include <string>

#include "figures/figures_job.hpp"

namespace uavform::app {

/// Checks the options of `figures` (before anything is simulated or written).
figures::FiguresJob MakeFiguresJob(const std::string& formats, const std::optional<std::string>& compare);

/// Plots the run in run_dir into out_dir and prints what was written; returns 0.
int Figures(figures::FiguresJob job, const std::filesystem::path& run_dir, const std::filesystem::path& out_dir);

}  // namespace uavform::app
