#pragma once
// Helpers for the run-folder tests: fresh folders (TempDir) and small files.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../test_files.hpp"

namespace uavform::run::test {

namespace fs = std::filesystem;
using ::uavform::test::TempDir;
using ::uavform::test::Slurp;

inline void Write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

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
