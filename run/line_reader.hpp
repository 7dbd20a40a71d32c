#pragma once
/// @file line_reader.hpp
/// Reads a text file line by line through a fixed buffer (no per-line
/// allocation): the run-folder readers parse each line in place.

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace uavform::run {

class LineReader {
 public:
  /// Longest line read: beyond it Next() throws RunFolderError
  /// "FILE:LINE: line: longer than 16 MiB ...".
  static constexpr size_t kMaxLineBytes = size_t{16} << 20;

  /// Throws RunFolderError "FILE: cannot read: <reason>".
  explicit LineReader(const std::filesystem::path& path);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  /// The next line without its '\n' (and '\r'); false at the end. The view
  /// is valid until the next call.
  bool Next(std::string_view& line);
  /// 1-based number of the line Next() returned last.
  size_t line_number() const { return line_; }
  /// True when the last line returned had no '\n' (the file ends in it).
  bool last_line_unterminated() const { return unterminated_; }

 private:
  bool Fill();

  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::string buf_;
  size_t begin_ = 0, end_ = 0;
  size_t line_ = 0;
  bool eof_ = false, unterminated_ = false;
};

/// Splits line at commas into at most max fields; returns the number of
/// fields the line has (which may exceed max: the extra ones are not stored).
size_t SplitFields(std::string_view line, std::string_view* fields, size_t max);

}  // namespace uavform::run
