#pragma once
/// @file statistics.hpp
/// The statistics a study's results are summed up with, shared by study/
/// (study.json's aggregates) and figures/ (the study figures), so that both
/// use one formula:
///  - the Wilson score interval of a share: for k successes in n, p = k/n,
///    centre (p + z²/2n) / (1 + z²/n), half-width
///    z sqrt(p(1-p)/n + z²/4n²) / (1 + z²/n), clipped to [0, 1];
///  - quantiles by linear interpolation between order statistics (Hyndman
///    and Fan's type 7, numpy's default): q(p) = x[floor(h)] + (h -
///    floor(h)) (x[floor(h)+1] - x[floor(h)]) with h = (n - 1) p on sorted x.

#include <vector>

namespace uavform::stats {

struct Interval {
  double lo = 0, hi = 0;
};

/// Wilson score interval for k successes in n trials (n > 0; [0, 1] for
/// n = 0), z = 1.959964 (95 %).
Interval WilsonInterval(long k, long n, double z = 1.959963984540054);

/// Type-7 quantile of sorted (ascending, non-empty) x at p in [0, 1].
double Quantile(const std::vector<double>& sorted, double p);

}  // namespace uavform::stats
