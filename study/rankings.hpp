#pragma once
/// @file rankings.hpp
/// The orders in which a study ranks its variants (the kept runs, the
/// report's lists), and the first k of a ranking kept as rows stream past,
/// so that neither needs the whole table in memory.
///
/// Each ranking gives a row a key (RankOf), the smallest first, or none when
/// the row is not in it. Keys end in the index, so no two rows tie:
///  - kSlowest: the variants that ran, those that stopped early (envelope
///    exit, integrator failure), then those that completed without
///    converging, each of the two by how far they ended (w_final_max_m2,
///    the largest first; missing counts as the largest), then the
///    converged by t_converged_s, latest first;
///  - kFastest: the variants that completed and converged, by t_converged_s;
///  - kLargestFinalW: the variants that ran with a w_final_max_m2, the largest first;
///  - kClosest: the variants that ran with a min_separation_m, the smallest first.

#include <algorithm>
#include <limits>
#include <optional>
#include <queue>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "study/results_table.hpp"

namespace uavform::study {

enum class Ranking { kSlowest, kFastest, kLargestFinalW, kClosest };

using RankKey = std::tuple<double, double, long>;

/// The row's key in the ranking (smaller ranks first), or none. Row: a
/// VariantRow, or any row with its index, status, converged,
/// t_converged_s, w_final_max_m2 and min_separation_m (figures/ keeps a
/// smaller one).
template <class Row>
std::optional<RankKey> RankOf(Ranking ranking, const Row& r) {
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

/// The k smallest of the values offered, in memory for k: a heap whose top
/// is the largest of the k so far.
template <class T>
class SmallestK {
 public:
  explicit SmallestK(size_t k) : k_(k) {}
  void Offer(const T& v) {
    if (heap_.size() < k_) {
      heap_.push(v);
    } else if (k_ > 0 && v < heap_.top()) {
      heap_.pop();
      heap_.push(v);
    }
  }
  /// The values kept, the smallest first.
  std::vector<T> Sorted() const {
    std::priority_queue<T> h = heap_;
    std::vector<T> out(h.size());
    for (size_t i = out.size(); i-- > 0; h.pop()) out[i] = h.top();
    return out;
  }

 private:
  size_t k_;
  std::priority_queue<T> heap_;
};

/// The rows of the table in the ranking, first first.
std::vector<const VariantRow*> Ranked(const ResultsTable& table, Ranking ranking);
/// The first k rows of `rows` in the ranking, first first, in memory for k.
template <class Row>
std::vector<const Row*> FirstRanked(const std::vector<Row>& rows, Ranking ranking, size_t k) {
  SmallestK<std::pair<RankKey, const Row*>> first(k);  // keys end in the index: no two tie
  for (const Row& r : rows) {
    if (const auto key = RankOf(ranking, r)) first.Offer({*key, &r});
  }
  std::vector<const Row*> out;
  for (const auto& [key, r] : first.Sorted()) out.push_back(r);
  return out;
}
inline std::vector<const VariantRow*> SlowestFirst(const ResultsTable& t) { return Ranked(t, Ranking::kSlowest); }
inline std::vector<const VariantRow*> FastestFirst(const ResultsTable& t) { return Ranked(t, Ranking::kFastest); }
inline std::vector<const VariantRow*> LargestFinalWFirst(const ResultsTable& t) { return Ranked(t, Ranking::kLargestFinalW); }
inline std::vector<const VariantRow*> ClosestFirst(const ResultsTable& t) { return Ranked(t, Ranking::kClosest); }

/// The first k variants of a ranking among the rows added, in memory for k
/// keys (a key ends in the row's index): what Ranked() gives the first k
/// of, for rows that arrive one at a time.
class TopRows {
 public:
  TopRows(Ranking ranking, long k) : ranking_(ranking), first_(static_cast<size_t>(std::max(0L, k))) {}
  void Add(const VariantRow& row) {
    if (const auto key = RankOf(ranking_, row)) first_.Offer(*key);
  }
  /// The indices of the variants kept, first first.
  std::vector<long> Indices() const;

 private:
  Ranking ranking_;
  SmallestK<RankKey> first_;
};

/// The kept variants (study.toml `keep`, `keep_by`), chosen as rows stream
/// past: `keep` of each ranking that keep_by names, in its order, without
/// repeats: "t_converged" the slowest to converge (kSlowest) and the
/// fastest; "w_final" the largest final w; "min_separation" the closest
/// approaches. Throws std::logic_error for another keep_by name.
class KeptSelection {
 public:
  KeptSelection(long keep, const std::vector<std::string>& keep_by);
  void Add(const VariantRow& row);
  std::vector<long> Indices() const;

 private:
  std::vector<TopRows> rankings_;  ///< in keep_by order
};

}  // namespace uavform::study
