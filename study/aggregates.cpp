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

AggregateBuilder::AggregateBuilder(double wing_span_m) { a_.wing_span_m = wing_span_m; }

void AggregateBuilder::Add(const VariantRow& r) {
  StudyAggregates& a = a_;
  ++a.variants;
  ++a.statuses[r.status];
  if (r.status == "invalid") return;
  ++a.ran;
  if (r.converged && r.t_converged_s) {
    ++a.converged;
    t_converged_s_.push_back(*r.t_converged_s);
  }
  if (r.min_separation_m) {
    const double span = a.wing_span_m;
    min_separation_m_.push_back(*r.min_separation_m);
    if (*r.min_separation_m < span) ++a.below_wing_span;
    const bool started_within = r.start_separation_m && *r.start_separation_m < span;
    a.started_within_wing_span += started_within;
    a.below_wing_span_from_outside += *r.min_separation_m < span && !started_within;
  }
}

StudyAggregates AggregateBuilder::Finish() {
  StudyAggregates a = a_;
  a.share_converged = a.ran ? static_cast<double>(a.converged) / a.ran : 0.0;
  a.share_converged_95 = WilsonInterval(a.converged, a.ran);
  a.t_converged_s = QuantilesOf(std::move(t_converged_s_));
  a.min_separation_m = QuantilesOf(std::move(min_separation_m_));
  t_converged_s_ = {};
  min_separation_m_ = {};
  return a;
}

StudyAggregates Aggregate(const study::ResultsTable& t, double wing_span_m) {
  AggregateBuilder b(wing_span_m);
  for (const study::VariantRow& r : t.rows) b.Add(r);
  return b.Finish();
}

}  // namespace uavform::study
