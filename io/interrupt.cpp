#include "io/interrupt.hpp"

#include <atomic>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <string>

namespace uavform::io {
namespace {

// Written by the handler, read by the loops: it must be lock-free to be
// touched from a signal handler.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void RecordSignal(int sig) {
  int none = 0;
  g_signal.compare_exchange_strong(none, sig, std::memory_order_relaxed);
}

}  // namespace

void InstallInterruptHandlers() {
  struct sigaction sa {};
  sa.sa_handler = RecordSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART | SA_RESETHAND;
  for (int sig : {SIGINT, SIGTERM}) {
    if (::sigaction(sig, &sa, nullptr) != 0) {
      throw std::runtime_error(std::string("InstallInterruptHandlers(): sigaction: ") + std::strerror(errno));
    }
  }
}

int InterruptSignal() { return g_signal.load(std::memory_order_relaxed); }

void ThrowIfInterrupted() {
  const int sig = InterruptSignal();
  if (sig != 0) throw Interrupted(sig);
}

void SimulateInterruptForTesting(int signal) { g_signal.store(signal, std::memory_order_relaxed); }

}  // namespace uavform::io
