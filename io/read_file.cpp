#include "io/read_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace uavform::io {

std::string WhyNotAFile(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(st)) return "it is a folder, not a file";
  if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st)) {
    return "it is not a regular file (a FIFO, socket or device)";
  }
  return {};
}

std::string ReadWholeFile(const std::filesystem::path& path) {
  if (const std::string why = WhyNotAFile(path); !why.empty()) {
    throw std::invalid_argument(path.string() + ": cannot read: " + why);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read: " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace uavform::io
