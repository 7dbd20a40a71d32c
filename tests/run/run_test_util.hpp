#pragma once
// Helpers for the run-folder tests: fresh folders and small files.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace uavform::run::test {

namespace fs = std::filesystem;

inline fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("uavform_run_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline void Write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

inline std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Names in dir that are temporary files of io/atomic_write (".*.tmp*").
inline int TemporariesIn(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (!f.empty() && f[0] == '.' && f.find(".tmp") != std::string::npos) ++n;
  }
  return n;
}

}  // namespace uavform::run::test
