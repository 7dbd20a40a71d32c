#include "io/data_files.hpp"

#include <cstdlib>
#include <string>
#include <system_error>

#include "io/bad_input.hpp"

namespace uavform::io {
namespace fs = std::filesystem;
namespace {

// The folder of the running binary; empty when /proc is not mounted.
fs::path ExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

const char* DataDirVariable() {
  const char* v = std::getenv("UAVFORM_DATA_DIR");
  return v && *v ? v : nullptr;
}

}  // namespace

std::vector<fs::path> DataDirs() {
  std::vector<fs::path> dirs;
  if (const char* v = DataDirVariable()) dirs.emplace_back(v);
  const fs::path exe_dir = ExecutableDir();
  if (!exe_dir.empty()) {
    dirs.push_back((exe_dir / ".." / "share" / "uavform").lexically_normal());
    std::error_code ec;
    if (fs::exists(exe_dir / "CMakeCache.txt", ec)) dirs.push_back(exe_dir / "share" / "uavform");
  }
  return dirs;
}

std::optional<fs::path> LookUpDataFile(const fs::path& relative) {
  for (const fs::path& dir : DataDirs()) {
    std::error_code ec;
    if (fs::exists(dir / relative, ec)) return dir / relative;
  }
  return std::nullopt;
}

fs::path FindDataFile(const fs::path& relative, std::string_view what) {
  if (auto found = LookUpDataFile(relative)) return *found;
  std::string looked;
  const char* variable = DataDirVariable();
  if (!variable) looked = "$UAVFORM_DATA_DIR (not set)";
  for (const fs::path& dir : DataDirs()) {
    std::error_code ec;
    std::string place = fs::absolute(dir, ec).lexically_normal().string();
    if (variable && dir == fs::path(variable)) {
      place = "$UAVFORM_DATA_DIR=" + place + (fs::is_directory(dir, ec) ? "" : " (not a folder)");
    }
    looked += (looked.empty() ? "" : ", ") + place;
  }
  throw BadInput("no " + std::string(what) + " " + relative.string() + ": looked in " + looked);
}

}  // namespace uavform::io
