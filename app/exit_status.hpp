#pragma once
/// @file exit_status.hpp
/// How uavform ends: the exception a command threw, turned into the one
/// line on stderr and the exit status (README "Using it"). This is where
/// the error policy of io/bad_input.hpp meets the shell:
///   BadInput (and its subtypes)           2, "uavform: error: <what>"
///   io::Interrupted, or any failure once
///   SIGINT/SIGTERM has been received      128 + signal, "uavform: interrupted"
///   std::logic_error (invalid_argument)   1, "uavform: internal error: <what>"
///   any other std::exception              1, "uavform: error: <what>"
///   anything else                         1, "uavform: internal error: unknown exception"

#include <exception>
#include <string>

namespace uavform::app {

inline constexpr int kExitRunFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitStoppedEarly = 3;

struct ExitStatus {
  int code = 0;
  std::string line;  ///< what to print on stderr, with its newline
};

/// The status for an exception, given the signal received so far (0 for
/// none; io::InterruptSignal() in the CLI).
ExitStatus ExitStatusOf(const std::exception_ptr& e, int signal);

/// The status of a command that returned `code` normally.
ExitStatus ExitStatusOfCode(int code, int signal);

}  // namespace uavform::app
