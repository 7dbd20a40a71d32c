#pragma once
// What the fuzz harnesses share. A harness is a LLVMFuzzerTestOneInput()
// that returns normally for every input uavform handles as it promises (a
// clean result, or the error its contract names), and calls Finding() for
// anything else; crashes, sanitizer reports, leaks and timeouts are findings
// too. The same source builds a libFuzzer binary (CMake preset `fuzz`) and a
// replay binary for the normal test suite (replay_main.cpp).

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

namespace uavform::fuzz {

/// An input uavform did not handle as promised: says what, and aborts (so
/// that libFuzzer keeps the input as a crash reproducer).
[[noreturn]] inline void Finding(const std::string& what) {
  std::fprintf(stderr, "uavform fuzz finding: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// The message of the exception being handled (inside a catch block).
inline std::string CurrentExceptionText() {
  try {
    throw;
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "(an exception that is not a std::exception)";
  }
}

}  // namespace uavform::fuzz
