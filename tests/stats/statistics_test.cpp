// stats/statistics.hpp against values computed independently: the Wilson
// interval from its closed form evaluated outside this code base (Python,
// double precision), the quantiles by hand from the type-7 definition.

#include "stats/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace uavform::stats {
namespace {

TEST(Statistics, WilsonIntervalMatchesItsClosedForm) {
  // 351 of 1000: p = 0.351, z = 1.959964.
  Interval i = WilsonInterval(351, 1000);
  EXPECT_NEAR(i.lo, 0.322039577987741, 1e-14);
  EXPECT_NEAR(i.hi, 0.381100796040954, 1e-14);
  i = WilsonInterval(7, 1000);
  EXPECT_NEAR(i.lo, 0.003394868400991, 1e-14);
  EXPECT_NEAR(i.hi, 0.014378315465767, 1e-14);
  // None and all: the interval touches 0 or 1 and is not empty.
  i = WilsonInterval(0, 20);
  EXPECT_EQ(i.lo, 0.0);
  EXPECT_NEAR(i.hi, 0.161125158052819, 1e-14);
  i = WilsonInterval(20, 20);
  EXPECT_NEAR(i.lo, 0.838874841947181, 1e-14);
  EXPECT_EQ(i.hi, 1.0);
}

TEST(Statistics, WilsonIntervalOfNothingIsEverything) {
  const Interval i = WilsonInterval(0, 0);
  EXPECT_EQ(i.lo, 0.0);
  EXPECT_EQ(i.hi, 1.0);
}

TEST(Statistics, WilsonIntervalNarrowsAsTheSampleGrows) {
  // The same share in ten times the trials: about 1/sqrt(10) of the width.
  const Interval a = WilsonInterval(35, 100), b = WilsonInterval(350, 1000);
  const double ratio = (b.hi - b.lo) / (a.hi - a.lo);
  EXPECT_NEAR(ratio, 1 / std::sqrt(10.0), 0.02);
  EXPECT_LT(a.lo, 0.35);
  EXPECT_GT(a.hi, 0.35);
}

TEST(Statistics, QuantileInterpolatesBetweenOrderStatistics) {
  const std::vector<double> x{1, 2, 3, 4};
  // h = (n - 1) p: 0.75 -> 1 + 0.75 (2 - 1); 1.5 -> 2.5; 2.25 -> 3.25.
  EXPECT_DOUBLE_EQ(Quantile(x, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.75), 3.25);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(x, 1.0), 4.0);
  // Uneven gaps: x = {0, 10, 100}, p = 0.75: h = 1.5 -> 10 + 0.5 * 90 = 55.
  EXPECT_DOUBLE_EQ(Quantile({0, 10, 100}, 0.75), 55.0);
  EXPECT_DOUBLE_EQ(Quantile({7.5}, 0.3), 7.5);
}

}  // namespace
}  // namespace uavform::stats
