#include "study/rankings.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace uavform::study {

std::vector<const VariantRow*> Ranked(const ResultsTable& t, Ranking ranking) {
  std::vector<std::pair<RankKey, const VariantRow*>> keyed;
  for (const VariantRow& r : t.rows) {
    if (const auto k = RankOf(ranking, r)) keyed.emplace_back(*k, &r);
  }
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<const VariantRow*> out;
  out.reserve(keyed.size());
  for (const auto& [k, r] : keyed) out.push_back(r);
  return out;
}

void TopRows::Add(const VariantRow& row) {
  if (k_ <= 0) return;
  const auto key = RankOf(ranking_, row);
  if (!key) return;
  if (static_cast<long>(heap_.size()) < k_) {
    heap_.push({*key, row});
  } else if (*key < heap_.top().key) {
    heap_.pop();
    heap_.push({*key, row});
  }
}

std::vector<VariantRow> TopRows::Sorted() const {
  std::priority_queue<Entry> h = heap_;
  std::vector<VariantRow> out(h.size());
  for (size_t i = out.size(); i-- > 0; h.pop()) out[i] = h.top().row;
  return out;
}

KeptSelection::KeptSelection(long keep, const std::vector<std::string>& keep_by) {
  for (const std::string& by : keep_by) {
    if (by == "t_converged") {
      rankings_.emplace_back(Ranking::kSlowest, keep);
      rankings_.emplace_back(Ranking::kFastest, keep);
    } else if (by == "w_final") {
      rankings_.emplace_back(Ranking::kLargestFinalW, keep);
    } else if (by == "min_separation") {
      rankings_.emplace_back(Ranking::kClosest, keep);
    } else {
      throw std::logic_error("KeptSelection(): unknown keep_by \"" + by + "\"");
    }
  }
}

void KeptSelection::Add(const VariantRow& row) {
  for (TopRows& t : rankings_) t.Add(row);
}

std::vector<long> KeptSelection::Indices() const {
  std::vector<long> out;
  std::set<long> seen;
  for (const TopRows& t : rankings_) {
    for (const VariantRow& r : t.Sorted()) {
      if (seen.insert(r.index).second) out.push_back(r.index);
    }
  }
  return out;
}

}  // namespace uavform::study
