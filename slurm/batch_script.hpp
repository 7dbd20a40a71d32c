#pragma once
/// @file batch_script.hpp
/// Slurm batch scripts, written as text, and their submission with sbatch
/// (docs/studies.md, "Slurm"). uavform writes two scripts per job: a job
/// array whose task K runs shard K of N, and one job that runs once every
/// task has succeeded (sbatch --dependency=afterok:<array job id>).
///
/// A script is bash: `#SBATCH` lines first (sbatch reads them up to the
/// first command), then `set -euo pipefail` and the command, run with exec
/// so that the job's exit status is uavform's. Paths on `#SBATCH` lines are
/// double-quoted with '"' escaped and, in log names, '%' doubled (sbatch's
/// rules); paths in the command are single-quoted bash words.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace uavform::slurm {

/// s as one bash word: in single quotes, each ' written as '\''.
std::string ShellQuote(std::string_view s);

/// A job (or job array) script.
struct BatchScript {
  std::string job_name;                ///< characters other than [A-Za-z0-9._-] become '_'
  std::filesystem::path log_dir;       ///< absolute; logs are <log_stem>-<job id>[_<task>].out / .err
  std::string log_stem;
  int array_tasks = 0;                 ///< 0: one job; N: --array=0-(N-1)
  std::vector<std::string> sbatch_args;  ///< extra `#SBATCH ARG` lines, after uavform's (so they win)
  std::vector<std::string> comment;    ///< lines of the comment above the command
  std::string command;                 ///< bash text: the uavform command line
};

/// The script's text. Throws BadInput for a log folder that an
/// #SBATCH line cannot name (a backslash or a control character in it) or
/// an sbatch argument CheckSbatchArg refuses.
std::string BatchScriptText(const BatchScript& s);

/// Throws BadInput unless arg is one sbatch option on one line:
/// it starts with '-' and holds no control character (a newline would end
/// the #SBATCH line and start a command).
void CheckSbatchArg(const std::string& arg);

/// sbatch on PATH, or an empty path.
std::filesystem::path FindSbatch();

/// Runs `sbatch --parsable ARGS... SCRIPT` and returns the job id it
/// prints. Throws std::runtime_error with sbatch's own message when it
/// fails.
std::string Submit(const std::filesystem::path& sbatch, const std::filesystem::path& script,
                   const std::vector<std::string>& args = {});

/// The executable of this process (/proc/self/exe): the scripts call the
/// uavform binary that wrote them.
std::filesystem::path SelfExe();

}  // namespace uavform::slurm
