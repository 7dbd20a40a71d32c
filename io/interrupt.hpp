#pragma once
/// @file interrupt.hpp
/// Stopping on SIGINT or SIGTERM without leaving half a file behind.
///
/// The handlers only record the signal (an atomic flag; nothing else is safe
/// in a signal handler). The long loops (the simulation's control samples,
/// the render's frames, the figures, the wait for ffmpeg) call
/// ThrowIfInterrupted(), whose exception unwinds through the owners of the
/// temporary files (io::StreamingFile, io::WriteAtomically,
/// run::RunFolderWriter), which remove them; files already renamed into
/// place are complete and stay. The CLI then prints one line and exits with
/// 128 + the signal (130 for SIGINT, 143 for SIGTERM), as a shell does.
///
/// The handlers are installed with SA_RESTART, so a signal never makes a
/// read or write fail half-way; and SA_RESETHAND, so a second signal of the
/// same kind ends the process at once (for a user who does not want to
/// wait for the clean-up).

#include <exception>

namespace uavform::io {

/// What ThrowIfInterrupted() throws. Not a std::runtime_error, so that no
/// catch of ordinary failures swallows it.
class Interrupted : public std::exception {
 public:
  explicit Interrupted(int signal) : signal_(signal) {}
  int signal() const { return signal_; }
  const char* what() const noexcept override { return "interrupted"; }

 private:
  int signal_;
};

/// Installs the SIGINT and SIGTERM handlers (once per process; the CLI
/// calls it first thing). Throws std::runtime_error if sigaction fails.
void InstallInterruptHandlers();

/// The first SIGINT or SIGTERM received since the handlers were installed,
/// or 0.
int InterruptSignal();

/// Throws Interrupted if a signal has been received. Cheap (one atomic
/// load): call it as often as a loop iterates.
void ThrowIfInterrupted();

/// For tests: records `signal` as if it had been received (0 clears it).
void SimulateInterruptForTesting(int signal);

}  // namespace uavform::io
