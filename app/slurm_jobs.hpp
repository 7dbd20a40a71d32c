#pragma once
/// @file slurm_jobs.hpp
/// `uavform study slurm` and `uavform render --slurm` (docs/studies.md,
/// "Slurm"): a job array whose task K runs shard K of N with --resume, and
/// one job after it (sbatch --dependency=afterok) that finishes the work:
/// `study merge`, or a render with --resume that finds every frame there,
/// draws the stills and encodes the videos. The scripts call this uavform
/// binary (/proc/self/exe) with absolute paths; the study or run folder must
/// be on a file system that every node sees at the same path.

#include <CLI/CLI.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "render/render_job.hpp"
#include "study/study_spec.hpp"

namespace uavform::app {

/// Tasks of the array when --tasks is not given (fewer when there are fewer
/// variants or frames).
inline constexpr int kDefaultSlurmTasks = 8;

struct SlurmArgs {
  std::optional<int> tasks;              ///< --tasks N
  std::vector<std::string> sbatch_args;  ///< --sbatch-arg ARG, each an `#SBATCH ARG` line
  bool submit = false;                   ///< --submit: run sbatch
};

/// Adds --tasks, --sbatch-arg and --submit to a command.
void AddSlurmOptions(CLI::App* c, SlurmArgs& a);

/// Checks the Slurm options before anything is written (BadInput, exit 2);
/// with --submit, that sbatch is on PATH (std::runtime_error, exit 1).
void CheckSlurmOptions(const SlurmArgs& a);

/// Writes DIR/slurm/array.sbatch (task K: `uavform study STUDY --out DIR
/// --shard K/N --resume`) and DIR/slurm/merge.sbatch (`uavform study merge
/// DIR`, with `--no-figures` when no_figures), and submits them with --submit. Refuses (StudyError) a DIR that
/// holds another study. STUDY is the absolute study_file, or, when
/// `shipped`, the shipped study's name as given (each node's binary finds it
/// beside itself). Returns the exit code.
int StudyOnSlurm(const std::filesystem::path& study_file, bool shipped, const study::StudySpec& spec, const std::filesystem::path& dir,
                 const SlurmArgs& a, bool no_figures = false);

/// Writes OUT/slurm/render-array.sbatch (task K: the render of frames
/// k = K mod N with --resume and no stills) and OUT/slurm/render-final.sbatch
/// (the same render with --resume: stills, and videos with --video), and
/// submits them with --submit. `render` is the parsed render command: every
/// render option given is passed on, except the ones the scripts set
/// themselves. Returns the exit code.
int RenderOnSlurm(const CLI::App& render, const render::RenderJob& job, const SlurmArgs& a);

}  // namespace uavform::app
