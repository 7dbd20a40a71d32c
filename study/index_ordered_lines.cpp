#include "study/index_ordered_lines.hpp"

#include <algorithm>

#include "run/number_text.hpp"
#include "study/results_table.hpp"

namespace uavform::study {

namespace {

// The first field as an index, or none.
std::optional<long> LeadingIndex(std::string_view line) {
  const auto v = run::ParseInt(line.substr(0, line.find(',')));
  if (!v || *v < 0) return std::nullopt;
  return static_cast<long>(*v);
}

}  // namespace

IndexOrderedLines::IndexOrderedLines(const std::filesystem::path& csv, BadIndex bad, size_t block_bytes)
    : reader_(csv, block_bytes), bad_(bad) {
  run::LineReader scan(csv, block_bytes);
  std::string_view line;
  if (!scan.Next(line)) {
    empty_file_ = true;
    return;
  }
  header_ = std::string(line);
  std::vector<At> all;
  bool rising = true;
  long last = -1;
  while (scan.Next(line)) {
    if (scan.last_line_unterminated() || line.empty()) continue;
    const auto index = LeadingIndex(line);
    if (!index) {
      if (bad == BadIndex::kSkip) continue;
      const std::string field(line.substr(0, line.find(',')));
      throw ResultsError(csv.string() + ":" + std::to_string(scan.line_number()) + ": index: \"" + field + "\" is not an index");
    }
    rising = rising && *index >= last;
    last = *index;
    all.push_back({*index, scan.line_offset()});
  }
  lines_ = all.size();
  if (!rising) {
    std::stable_sort(all.begin(), all.end(), [](const At& a, const At& b) { return a.index < b.index; });
    order_ = std::move(all);
  }
  reader_.Next(line);  // the header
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
    const auto i = LeadingIndex(line);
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
