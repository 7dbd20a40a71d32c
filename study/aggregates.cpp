#include "study/aggregates.hpp"

#include <algorithm>
#include <cmath>

namespace uavform::study {

namespace {

std::optional<Quantiles> QuantilesOf(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  Quantiles q;
  q.n = static_cast<long>(v.size());
  for (int i = 0; i < 5; ++i) q.q[i] = Quantile(v, kQuantileLevels[i]);
  return q;
}

}  // namespace

StudyAggregates Aggregate(const study::ResultsTable& t, double wing_span_m) {
  StudyAggregates a;
  a.wing_span_m = wing_span_m;
  std::vector<double> tc, sep;
  for (const study::VariantRow& r : t.rows) {
    ++a.variants;
    ++a.statuses[r.status];
    if (r.status == "invalid") continue;
    ++a.ran;
    if (r.converged && r.t_converged_s) {
      ++a.converged;
      tc.push_back(*r.t_converged_s);
    }
    if (r.min_separation_m) {
      sep.push_back(*r.min_separation_m);
      if (*r.min_separation_m < wing_span_m) ++a.below_wing_span;
      const bool started_within = r.start_separation_m && *r.start_separation_m < wing_span_m;
      a.started_within_wing_span += started_within;
      a.below_wing_span_from_outside += *r.min_separation_m < wing_span_m && !started_within;
    }
  }
  a.share_converged = a.ran ? static_cast<double>(a.converged) / a.ran : 0.0;
  a.share_converged_95 = WilsonInterval(a.converged, a.ran);
  a.t_converged_s = QuantilesOf(tc);
  a.min_separation_m = QuantilesOf(sep);
  return a;
}

}  // namespace uavform::study
