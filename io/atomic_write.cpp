#include "io/atomic_write.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace uavform::io {

namespace fs = std::filesystem;

fs::path TemporaryPathFor(const fs::path& path) {
  return path.parent_path() / ("." + path.stem().string() + ".tmp" + path.extension().string());
}

void WriteAtomically(const fs::path& path, std::string_view who, const std::function<void(const fs::path& tmp)>& write) {
  const fs::path tmp = TemporaryPathFor(path);
  auto fail = [&](const std::string& why) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error(std::string(who) + ": " + why);
  };
  try {
    write(tmp);
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
  std::error_code ec;
  if (!fs::is_regular_file(tmp, ec)) fail("nothing was written to " + tmp.string());
  fs::rename(tmp, path, ec);
  if (ec) fail("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
}

void WriteFileAtomic(const fs::path& path, std::string_view text, std::string_view who) {
  WriteAtomically(path, who, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(std::string(who) + ": cannot write " + tmp.string() + ": " + std::strerror(errno));
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) throw std::runtime_error(std::string(who) + ": cannot write " + tmp.string() + ": " + std::strerror(errno));
  });
}

}  // namespace uavform::io
