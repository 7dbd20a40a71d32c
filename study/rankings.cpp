#include "study/rankings.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace uavform::study {

std::optional<RankKey> RankOf(Ranking ranking, const VariantRow& r) {
  const bool ran = r.status != "invalid";
  switch (ranking) {
    case Ranking::kSlowest: {
      if (!ran) return std::nullopt;
      // Within the stopped-early and the never-converged, the farthest from
      // the formation at the end first (a missing w_final_max counts as the
      // farthest).
      const int failed = r.status != "completed" ? 2 : (!r.converged ? 1 : 0);
      const double how_slow =
          failed ? r.w_final_max_m2.value_or(std::numeric_limits<double>::infinity()) : r.t_converged_s.value_or(0.0);
      return RankKey{-failed, -how_slow, r.index};
    }
    case Ranking::kFastest:
      if (r.status != "completed" || !r.converged || !r.t_converged_s) return std::nullopt;
      return RankKey{*r.t_converged_s, 0.0, r.index};
    case Ranking::kLargestFinalW:
      if (!ran || !r.w_final_max_m2) return std::nullopt;
      return RankKey{-*r.w_final_max_m2, 0.0, r.index};
    case Ranking::kClosest:
      if (!ran || !r.min_separation_m) return std::nullopt;
      return RankKey{*r.min_separation_m, 0.0, r.index};
  }
  return std::nullopt;
}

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
