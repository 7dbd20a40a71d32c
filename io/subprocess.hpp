#pragma once
/// @file subprocess.hpp
/// Running another program (ffmpeg, sbatch) as uavform's child: no shell,
/// stdin from /dev/null, stdout and stderr into one pipe, and stopped with
/// uavform when SIGINT or SIGTERM arrives (io/interrupt.hpp).

#include <string>
#include <vector>

namespace uavform::io {

/// A finished child: its wait status and the end of what it printed.
struct ChildResult {
  int status = 0;      ///< as waitpid() gives it (WIFEXITED, WEXITSTATUS, ...)
  std::string output;  ///< stdout and stderr interleaved; the last 64 KiB
  /// The exit code, or -1 when a signal ended the child.
  int exit_code() const;
};

/// Runs args[0] (a path) with args as its argv. Checks for an interruption
/// every 100 ms while the child runs; on one, the child is sent SIGTERM
/// (SIGKILL after 2 s), reaped, and io::Interrupted thrown. Throws
/// std::runtime_error "WHO: cannot start PROGRAM: REASON" when it cannot
/// be started.
ChildResult RunProgram(const std::vector<std::string>& args, const std::string& who);

/// A program's output as one line: its non-empty lines, trailing blanks
/// removed, joined by "; "; when longer than max_chars, "..." and its last
/// max_chars characters.
std::string OneLine(const std::string& text, size_t max_chars = 600);

/// A wait status in words: "exit status 1", "killed by signal Terminated".
std::string DescribeWaitStatus(int status);

}  // namespace uavform::io
