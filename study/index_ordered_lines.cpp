#include "study/index_ordered_lines.hpp"

#include <algorithm>

#include "run/number_text.hpp"
#include "study/results_table.hpp"

namespace uavform::study {

namespace {

// The first field (quoted or not, as RFC 4180 allows) as an index, or none;
// with need_comma, none for a line with no comma (not a timing line).
std::optional<long> LeadingIndex(std::string_view line, bool need_comma) {
  const size_t comma = line.find(',');
  if (need_comma && comma == std::string_view::npos) return std::nullopt;
  std::string_view field = line.substr(0, comma);
  if (field.size() >= 2 && field.front() == '"' && field.back() == '"') field = field.substr(1, field.size() - 2);
  const auto v = run::ParseInt(field);
  if (!v || *v < 0) return std::nullopt;
  return static_cast<long>(*v);
}

// The first field for a message: at most 40 bytes, anything unprintable as '?'.
std::string Shown(std::string_view line) {
  std::string s(line.substr(0, std::min<size_t>(line.find(','), 40)));
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  }
  return s;
}

}  // namespace

IndexOrderedLines::IndexOrderedLines(const std::filesystem::path& csv, BadIndex bad, size_t block_bytes,
                                     const std::function<void(const std::string& header)>& check_header)
    : reader_(csv, block_bytes), bad_(bad) {
  std::string_view line;
  if (!reader_.Next(line)) {
    empty_file_ = true;
    return;
  }
  header_ = std::string(line);
  if (check_header) check_header(header_);
  // A pass over the indices alone: whether they rise, and how many lines.
  bool rising = true;
  long last = -1;
  ForEachIndex(csv, block_bytes, [&](long index, std::uint64_t) {
    rising = rising && index >= last;
    last = index;
    ++lines_;
  });
  if (rising) return;
  // Out of order: a second pass keeps every line's index and offset. Sorted
  // by (index, offset), a repeated index keeps file order.
  order_.reserve(lines_);
  ForEachIndex(csv, block_bytes, [&](long index, std::uint64_t offset) { order_.push_back({index, offset}); });
  std::sort(order_.begin(), order_.end(),
            [](const At& a, const At& b) { return a.index != b.index ? a.index < b.index : a.offset < b.offset; });
}

void IndexOrderedLines::ForEachIndex(const std::filesystem::path& csv, size_t block_bytes,
                                     const std::function<void(long index, std::uint64_t offset)>& each) const {
  run::LineReader scan(csv, block_bytes);
  std::string_view line;
  scan.Next(line);  // the header
  while (scan.Next(line)) {
    if (scan.last_line_unterminated() || line.empty()) continue;
    const auto index = LeadingIndex(line, bad_ == BadIndex::kSkip);
    if (!index) {
      if (bad_ == BadIndex::kSkip) continue;
      throw ResultsError(csv.string() + ":" + std::to_string(scan.line_number()) + ": index: \"" + Shown(line) + "\" is not an index");
    }
    each(*index, scan.line_offset());
  }
}

bool IndexOrderedLines::Next(long& index, std::string_view& line) {
  if (next_ >= lines_) return false;
  if (!order_.empty()) {
    reader_.Seek(order_[next_].offset, 0);
    reader_.Next(line);
    index = order_[next_++].index;
    return true;
  }
  // In order: the next line the first pass counted (empty lines and, with
  // kSkip, lines without an index are passed over as they were then).
  while (reader_.Next(line)) {
    if (line.empty()) continue;
    const auto i = LeadingIndex(line, bad_ == BadIndex::kSkip);
    if (!i) continue;
    index = *i;
    ++next_;
    return true;
  }
  return false;
}

IndexMerge::IndexMerge(std::vector<std::unique_ptr<IndexOrderedLines>> sources)
    : sources_(std::move(sources)), lines_(sources_.size()) {
  for (size_t s = 0; s < sources_.size(); ++s) Advance(s);
}

void IndexMerge::Advance(size_t s) {
  long index = 0;
  if (sources_[s]->Next(index, lines_[s])) heap_.push({index, s});
}

bool IndexMerge::Next(long& index, std::string_view& line, size_t& source) {
  if (pending_ != SIZE_MAX) Advance(pending_);
  pending_ = SIZE_MAX;
  if (heap_.empty()) return false;
  const Head h = heap_.top();
  heap_.pop();
  index = h.index;
  source = h.source;
  line = lines_[source];
  pending_ = source;
  return true;
}

}  // namespace uavform::study
