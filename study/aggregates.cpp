#include "study/aggregates.hpp"

#include <algorithm>
#include <cmath>

namespace uavform::study {

Interval WilsonInterval(long k, long n, double z) {
  if (n <= 0) return {0, 1};
  const double p = static_cast<double>(k) / n, z2 = z * z, nn = static_cast<double>(n);
  const double denom = 1 + z2 / nn;
  const double centre = (p + z2 / (2 * nn)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double Quantile(const std::vector<double>& x, double p) {
  const double h = (static_cast<double>(x.size()) - 1) * p;
  const size_t lo = static_cast<size_t>(std::floor(h));
  if (lo + 1 >= x.size()) return x.back();
  return x[lo] + (h - static_cast<double>(lo)) * (x[lo + 1] - x[lo]);
}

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

StudyAggregates Aggregate(const run::ResultsTable& t, double wing_span_m) {
  StudyAggregates a;
  a.wing_span_m = wing_span_m;
  std::vector<double> tc, sep;
  for (const run::VariantRow& r : t.rows) {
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
    }
  }
  a.share_converged = a.ran ? static_cast<double>(a.converged) / a.ran : 0.0;
  a.share_converged_95 = WilsonInterval(a.converged, a.ran);
  a.t_converged_s = QuantilesOf(tc);
  a.min_separation_m = QuantilesOf(sep);
  return a;
}

}  // namespace uavform::study
