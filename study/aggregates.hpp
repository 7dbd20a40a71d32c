#pragma once
/// @file aggregates.hpp
/// What a study found, summed up from its results table (study.json):
///  - the share of variants that converged, with its Wilson score 95 %
///    interval: for k successes in n, p = k/n, z = 1.959964,
///    centre (p + z²/2n) / (1 + z²/n), half-width
///    z sqrt(p(1-p)/n + z²/4n²) / (1 + z²/n);
///  - quantiles (5, 25, 50, 75, 95 %) of t_converged_s over the converged
///    variants and of min_separation_m over the variants that ran, by
///    linear interpolation between order statistics (Hyndman and Fan's
///    type 7, numpy's default): q(p) = x[floor(h)] + (h - floor(h))
///    (x[floor(h)+1] - x[floor(h)]) with h = (n - 1) p on sorted x;
///  - the variants whose closest approach was below the wing span, and of
///    them those whose start was not already (start_separation_m >= span);
///  - the statuses counted.
/// Shares are of the variants that ran (status other than invalid).

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "study/results_table.hpp"
#include "stats/statistics.hpp"

namespace uavform::study {

// The formulas live in run/statistics.hpp (figures/ uses them too).
using stats::Interval;
using stats::Quantile;
using stats::WilsonInterval;

inline constexpr double kQuantileLevels[5] = {0.05, 0.25, 0.50, 0.75, 0.95};

struct Quantiles {
  double q[5] = {0, 0, 0, 0, 0};  ///< at kQuantileLevels
  long n = 0;                     ///< values they are taken over
};

struct StudyAggregates {
  long variants = 0;
  long ran = 0;  ///< not invalid
  long converged = 0;
  double share_converged = 0;  ///< converged / ran
  Interval share_converged_95;
  std::optional<Quantiles> t_converged_s;
  std::optional<Quantiles> min_separation_m;
  double wing_span_m = 0;
  long below_wing_span = 0;
  long started_within_wing_span = 0;    ///< of the variants that ran: two UAVs closer than the span at t = 0
  long below_wing_span_from_outside = 0;  ///< below the span although no pair started within it
  std::map<std::string, long> statuses;
};

/// The aggregates of rows that arrive one at a time (a streaming merge):
/// counts as they come, and the two quantile columns (t_converged_s of the
/// converged, min_separation_m of the variants that ran) held as 8 bytes per
/// value, sorted at the end, so the quantiles are exact.
class AggregateBuilder {
 public:
  explicit AggregateBuilder(double wing_span_m);
  void Add(const VariantRow& row);
  StudyAggregates Finish();

 private:
  StudyAggregates a_;
  std::vector<double> t_converged_s_, min_separation_m_;
};

StudyAggregates Aggregate(const study::ResultsTable& table, double wing_span_m);

}  // namespace uavform::study
