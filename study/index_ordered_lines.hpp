#pragma once
/// @file index_ordered_lines.hpp
/// The data lines of CSV files whose first field is a variant index (a
/// study's shard rows and timings), read in index order whatever order they
/// were written in, with memory that does not grow with the rows of a file
/// written in order.
///
/// A shard run on one thread is written in index order; one run on several
/// threads in the order its variants finished. IndexOrderedLines reads the
/// first field of every line once (nothing else is parsed, nothing kept);
/// if the indices rise, it then reads the file straight through. Otherwise a
/// second pass keeps the index and byte offset of each line (16 bytes a
/// line), sorts them (a repeated index keeps file order) and each line is
/// read at its offset; the lines of a file written by a few threads are
/// nearly in order, so those reads fall in the block already in memory.
///
/// IndexMerge interleaves several of them with a heap of one cursor each:
/// the merged order is by index, equal indices in source order.
///
/// Empty lines, and a last line without its '\n' (torn by a kill while it
/// was written), are left out.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <queue>
#include <string>
#include <string_view>
#include <vector>

#include "run/line_reader.hpp"

namespace uavform::study {

class IndexOrderedLines {
 public:
  /// What a line whose first field is not an index does.
  enum class BadIndex { kRefuse, kSkip };

  /// Reads the header, calls check_header with it (which may throw), then
  /// the indices (the first pass; a second one for a file out of order).
  /// With kRefuse, a line whose first field is not a non-negative integer
  /// (quoted or not) throws ResultsError "FILE:LINE: index: \"TEXT\" is not
  /// an index"; with kSkip it is left out, as is a line with no comma. An
  /// empty file has no header and no lines. block_bytes: the most read at
  /// once (a merge of many files gives each less).
  IndexOrderedLines(const std::filesystem::path& csv, BadIndex bad, size_t block_bytes = run::LineReader::kDefaultBlockBytes,
                    const std::function<void(const std::string& header)>& check_header = {});

  const std::filesystem::path& path() const { return reader_.path(); }
  /// The first line (empty for an empty file).
  const std::string& header() const { return header_; }
  bool empty_file() const { return empty_file_; }
  /// The lines to come, counted in the first pass.
  size_t lines() const { return lines_; }
  /// Whether the file was in index order (no offsets kept).
  bool in_order() const { return order_.empty(); }

  /// The next line in index order, false after the last. The view is valid
  /// until the next call; reader().line_number() is its line in the file.
  bool Next(long& index, std::string_view& line);
  run::LineReader& reader() { return reader_; }

 private:
  struct At {
    long index;
    std::uint64_t offset;
  };
  void ForEachIndex(const std::filesystem::path& csv, size_t block_bytes,
                    const std::function<void(long index, std::uint64_t offset)>& each) const;

  run::LineReader reader_;
  std::string header_;
  bool empty_file_ = false;
  std::vector<At> order_;  ///< every line, sorted by index; empty when the file was in order
  size_t lines_ = 0, next_ = 0;
  BadIndex bad_;
};

/// The lines of several IndexOrderedLines in one index order; equal indices
/// come one after another, in the order of the sources.
class IndexMerge {
 public:
  explicit IndexMerge(std::vector<std::unique_ptr<IndexOrderedLines>> sources);
  /// The next line; source: the one it came from. The view is valid until the next call.
  bool Next(long& index, std::string_view& line, size_t& source);
  IndexOrderedLines& source(size_t s) { return *sources_[s]; }
  size_t size() const { return sources_.size(); }

 private:
  struct Head {
    long index;
    size_t source;
    bool operator>(const Head& o) const { return index != o.index ? index > o.index : source > o.source; }
  };
  void Advance(size_t s);

  std::vector<std::unique_ptr<IndexOrderedLines>> sources_;
  std::vector<std::string_view> lines_;  ///< each source's current line
  std::priority_queue<Head, std::vector<Head>, std::greater<Head>> heap_;
  size_t pending_ = SIZE_MAX;  ///< the source whose line was returned last, advanced by the next call
};

}  // namespace uavform::study
