#include "app/exit_status.hpp"

#include <stdexcept>

#include "io/bad_input.hpp"
#include "io/interrupt.hpp"

namespace uavform::app {
namespace {

ExitStatus Interrupted(int signal) { return {128 + signal, "uavform: interrupted\n"}; }

}  // namespace

ExitStatus ExitStatusOf(const std::exception_ptr& e, int signal) {
  try {
    std::rethrow_exception(e);
  } catch (const io::Interrupted& i) {
    return Interrupted(i.signal());
  } catch (const BadInput& b) {
    return {kExitBadInput, std::string("uavform: error: ") + b.what() + "\n"};
  } catch (const std::logic_error& l) {
    // A failure caused by the signal (ffmpeg stopped by the terminal's
    // SIGINT, say) is the interruption, not an error of its own.
    if (signal) return Interrupted(signal);
    return {kExitRunFailure, std::string("uavform: internal error: ") + l.what() + "\n"};
  } catch (const std::exception& x) {
    if (signal) return Interrupted(signal);
    return {kExitRunFailure, std::string("uavform: error: ") + x.what() + "\n"};
  } catch (...) {
    if (signal) return Interrupted(signal);
    return {kExitRunFailure, "uavform: internal error: unknown exception\n"};
  }
}

ExitStatus ExitStatusOfCode(int code, int signal) {
  // A signal that came after the last check still stops a script.
  if (signal) return Interrupted(signal);
  return {code, ""};
}

}  // namespace uavform::app
