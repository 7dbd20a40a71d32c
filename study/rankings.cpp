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

std::vector<long> TopRows::Indices() const {
  std::vector<long> out;
  for (const RankKey& key : first_.Sorted()) out.push_back(std::get<2>(key));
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
    for (long i : t.Indices()) {
      if (seen.insert(i).second) out.push_back(i);
    }
  }
  return out;
}

}  // namespace uavform::study
