#pragma once
// Files for tests: a fresh folder of their own and a file's bytes. Shared by
// every test executable (include it by its relative path).

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace uavform::test {

/// An empty folder under the temporary directory, named after the test and
/// this process (ctest runs each test in a process of its own).
inline std::filesystem::path FreshDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("uavform_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// The bytes of a file ("" if it cannot be read).
inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace uavform::test
