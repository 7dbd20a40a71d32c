#include "io/read_file.hpp"
#include "io/bad_input.hpp"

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

std::string ReadWholeFile(const std::filesystem::path& path, std::string_view what) {
  const std::string cannot = ": cannot read" + (what.empty() ? std::string() : " " + std::string(what)) + ": ";
  if (const std::string why = WhyNotAFile(path); !why.empty()) throw BadInput(path.string() + cannot + why);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput(path.string() + cannot + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path.string() + cannot + "read error");
  return s.str();
}

}  // namespace uavform::io
