#pragma once
/// @file line_reader.hpp
/// Reads a text file line by line through a fixed buffer (no per-line
/// allocation): the run-folder readers parse each line in place.

#include <cstdint>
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

  /// Largest read block (a small file is read in one block of its size).
  static constexpr size_t kDefaultBlockBytes = size_t{1} << 20;
  /// What the first read after a Seek outside the block reads.
  static constexpr size_t kSeekReadBytes = size_t{16} << 10;

  /// Throws RunFolderError "FILE: cannot read: <reason>". block_bytes: the
  /// most read at once (a reader of many files at a time gives less).
  explicit LineReader(const std::filesystem::path& path, size_t block_bytes = kDefaultBlockBytes);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  /// The next line without its '\n' (and '\r'); false at the end. The view
  /// is valid until the next call.
  bool Next(std::string_view& line);
  const std::filesystem::path& path() const { return path_; }
  /// 1-based number of the line Next() returned last.
  size_t line_number() const;
  /// True when the last line returned had no '\n' (the file ends in it).
  bool last_line_unterminated() const { return unterminated_; }
  /// Byte offset in the file of the line Next() returned last.
  std::uint64_t line_offset() const { return line_offset_; }
  /// The next Next() returns the line that starts at byte `offset`, which
  /// becomes line number `line` (0: not known; line_number() is then
  /// counted from the file when asked). Within the block in memory it moves
  /// there without reading; otherwise it reads from there. Throws
  /// RunFolderError for a seek that fails.
  void Seek(std::uint64_t offset, size_t line);

 private:
  bool Fill();

  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::string buf_;
  size_t begin_ = 0, end_ = 0;
  std::uint64_t buf_offset_ = 0;  ///< file offset of buf_[0]
  std::uint64_t line_offset_ = 0;
  size_t short_read_ = 0;  ///< the next read's size after a Seek outside the block; 0: the block
  mutable size_t line_ = 0;
  mutable bool line_known_ = true;  ///< false after a Seek to an unknown line, until asked
  bool eof_ = false, unterminated_ = false;
};

/// The lines of a file (as LineReader reads them), for a caller that
/// reserves room before reading it.
size_t CountLines(const std::filesystem::path& path);

/// Splits line at commas into at most max fields; returns the number of
/// fields the line has (which may exceed max: the extra ones are not stored).
size_t SplitFields(std::string_view line, std::string_view* fields, size_t max);

}  // namespace uavform::run
