#pragma once
// Opening an HTML report from disk in headless Chromium (Debian package
// chromium, installed by scripts/setup.sh), as a user would, to check what
// it shows: the DOM after loading, or a screenshot.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../test_files.hpp"

namespace uavform::test {

/// The chromium binary, or "" when it is not installed.
inline std::string ChromiumPath() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (access(p, X_OK) == 0) return p;
  }
  return {};
}

/// Runs chromium on file://page with one action ("--dump-dom", or
/// "--screenshot=FILE --window-size=W,H") and returns its standard output.
/// Root needs --no-sandbox; a fresh profile and no network services keep
/// the run independent of anything outside the page. Killed after 90 s.
inline std::string RunChromium(const std::filesystem::path& page, const std::string& action, int* status = nullptr) {
  static int calls = 0;
  const TempDir tmp("chromium_" + std::to_string(calls++));
  const std::string cmd = "timeout 90 " + ChromiumPath() +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                          " --disable-background-networking --disable-component-update --disable-sync"
                          " --user-data-dir=" + (tmp / "profile").string() + " " + action + " 'file://" +
                          std::filesystem::absolute(page).string() + "' > " + (tmp / "out").string() + " 2> " +
                          (tmp / "err").string();
  const int rc = std::system(cmd.c_str());
  if (status) *status = rc;
  std::ifstream f(tmp / "out");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace uavform::test
