#include "run/line_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "io/read_file.hpp"
#include "run/run_error.hpp"

namespace uavform::run {

namespace {
constexpr size_t kBlockBytes = 1 << 20;
}  // namespace


LineReader::LineReader(const std::filesystem::path& path) : path_(path) {
  if (const std::string why = io::WhyNotAFile(path); !why.empty()) {
    throw RunFolderError(path.string() + ": cannot read: " + why);
  }
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw RunFolderError(path.string() + ": cannot read: " + std::strerror(errno));
  // One block of the file's size for a small file (the fixed block was
  // zeroed for each of a folder's files, 40 % of reading a small folder),
  // 1 MiB for a large one.
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  buf_.resize(ec ? kBlockBytes : std::clamp<size_t>(static_cast<size_t>(size) + 1, 4096, kBlockBytes));
}

LineReader::~LineReader() {
  if (file_) std::fclose(file_);
}

bool LineReader::Fill() {
  if (eof_) return false;
  // Keep the unfinished line at the front, then read after it.
  const size_t keep = end_ - begin_;
  if (begin_ > 0) std::memmove(buf_.data(), buf_.data() + begin_, keep);
  begin_ = 0;
  end_ = keep;
  if (keep >= kMaxLineBytes) {
    // Not a line of a run-folder file (those are a few kB at most): NUL
    // bytes, a binary file. Refused before it takes all memory.
    throw RunFolderError(path_.string() + ":" + std::to_string(line_ + 1) + ": line: longer than " +
                         std::to_string(kMaxLineBytes >> 20) + " MiB without a newline (not a CSV of uavform's)");
  }
  if (end_ == buf_.size()) buf_.resize(buf_.size() * 2);  // a line longer than the buffer
  const size_t n = std::fread(buf_.data() + end_, 1, buf_.size() - end_, file_);
  if (n == 0) {
    if (std::ferror(file_)) throw RunFolderError(path_.string() + ": cannot read: " + std::strerror(errno));
    eof_ = true;
    return false;
  }
  end_ += n;
  return true;
}

bool LineReader::Next(std::string_view& line) {
  for (;;) {
    const char* start = buf_.data() + begin_;
    const void* nl = std::memchr(start, '\n', end_ - begin_);
    if (nl) {
      const size_t len = static_cast<const char*>(nl) - start;
      line = std::string_view(start, len);
      begin_ += len + 1;
      unterminated_ = false;
      break;
    }
    if (!Fill()) {
      if (begin_ == end_) return false;
      line = std::string_view(buf_.data() + begin_, end_ - begin_);
      begin_ = end_;
      unterminated_ = true;
      break;
    }
  }
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  ++line_;
  return true;
}

size_t SplitFields(std::string_view line, std::string_view* fields, size_t max) {
  size_t n = 0, start = 0;
  for (;;) {
    const size_t c = line.find(',', start);
    const size_t len = (c == std::string_view::npos ? line.size() : c) - start;
    if (n < max) fields[n] = line.substr(start, len);
    ++n;
    if (c == std::string_view::npos) return n;
    start = c + 1;
  }
}

}  // namespace uavform::run
