#include "run/line_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "io/read_file.hpp"
#include "run/run_error.hpp"

namespace uavform::run {

LineReader::LineReader(const std::filesystem::path& path, size_t block_bytes) : path_(path) {
  if (const std::string why = io::WhyNotAFile(path); !why.empty()) {
    throw RunFolderError(path.string() + ": cannot read: " + why);
  }
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw RunFolderError(path.string() + ": cannot read: " + std::strerror(errno));
  // One block of the file's size for a small file (the fixed block was
  // zeroed for each of a folder's files, 40 % of reading a small folder),
  // block_bytes (1 MiB) for a large one.
  block_bytes = std::max<size_t>(block_bytes, 4096);
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  buf_.resize(ec ? block_bytes : std::clamp<size_t>(static_cast<size_t>(size) + 1, 4096, block_bytes));
}

LineReader::~LineReader() {
  if (file_) std::fclose(file_);
}

bool LineReader::Fill() {
  if (eof_) return false;
  // Keep the unfinished line at the front, then read after it.
  const size_t keep = end_ - begin_;
  if (begin_ > 0) std::memmove(buf_.data(), buf_.data() + begin_, keep);
  buf_offset_ += begin_;
  begin_ = 0;
  end_ = keep;
  if (keep >= kMaxLineBytes) {
    // Not a line of a run-folder file (those are a few kB at most): NUL
    // bytes, a binary file. Refused before it takes all memory.
    throw RunFolderError(path_.string() + ":" + std::to_string(line_ + 1) + ": line: longer than " +
                         std::to_string(kMaxLineBytes >> 20) + " MiB without a newline (not a CSV of uavform's)");
  }
  if (end_ == buf_.size()) buf_.resize(buf_.size() * 2);  // a line longer than the buffer
  size_t want = buf_.size() - end_;
  if (short_read_ > 0) {  // the first read after a Seek away from the block
    want = std::min(want, short_read_);
    short_read_ = 0;
  }
  const size_t n = std::fread(buf_.data() + end_, 1, want, file_);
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
      line_offset_ = buf_offset_ + begin_;
      begin_ += len + 1;
      unterminated_ = false;
      break;
    }
    if (!Fill()) {
      if (begin_ == end_) return false;
      line = std::string_view(buf_.data() + begin_, end_ - begin_);
      line_offset_ = buf_offset_ + begin_;
      begin_ = end_;
      unterminated_ = true;
      break;
    }
  }
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line_known_) ++line_;
  return true;
}

void LineReader::Seek(std::uint64_t offset, size_t line) {
  line_known_ = line != 0;
  line_ = line_known_ ? line - 1 : 0;
  if (offset >= buf_offset_ && offset <= buf_offset_ + end_) {
    begin_ = static_cast<size_t>(offset - buf_offset_);
    return;
  }
  if (fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0) {
    throw RunFolderError(path_.string() + ": cannot seek to byte " + std::to_string(offset) + ": " + std::strerror(errno));
  }
  buf_offset_ = offset;
  begin_ = end_ = 0;
  eof_ = false;
  // Reads at offsets in no order would each read a whole block for one
  // line: the first read after the seek is short, later ones whole.
  short_read_ = kSeekReadBytes;
}

size_t LineReader::line_number() const {
  if (line_known_) return line_;
  // After a Seek to an unknown line: count the line breaks before it (an
  // error message's line, read once).
  std::FILE* f = std::fopen(path_.c_str(), "rb");
  size_t n = 1;
  if (f) {
    std::string block(1 << 16, '\0');
    std::uint64_t left = line_offset_;
    while (left > 0) {
      const size_t got = std::fread(block.data(), 1, static_cast<size_t>(std::min<std::uint64_t>(left, block.size())), f);
      if (got == 0) break;
      n += static_cast<size_t>(std::count(block.begin(), block.begin() + static_cast<long>(got), '\n'));
      left -= got;
    }
    std::fclose(f);
  }
  line_ = n;
  line_known_ = true;
  return n;
}

size_t CountLines(const std::filesystem::path& path) {
  LineReader in(path);
  std::string_view line;
  size_t lines = 0;
  while (in.Next(line)) ++lines;
  return lines;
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
