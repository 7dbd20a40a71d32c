// The plot layout (figures/plot_layout.hpp) without PLplot: each panel's
// window from ComputeRanges, the y labels' distance and the plots' left
// edge, and the legend from CollectLegend, against values worked out by
// hand from the rules the header states.
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "figures/figure_plot.hpp"
#include "figures/plot_layout.hpp"
#include "../test_files.hpp"
#include "io/bad_input.hpp"

#include <unistd.h>

namespace uavform::figures {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

::testing::AssertionResult IsRange(const AxisRange& r, double lo, double hi) {
  constexpr double kTol = 1e-12;
  if (std::abs(r.lo - lo) <= kTol && std::abs(r.hi - hi) <= kTol) {
    return ::testing::AssertionSuccess();
  }
  std::ostringstream o;
  o << std::setprecision(17) << "[" << r.lo << ", " << r.hi << "], expected [" << lo << ", " << hi
    << "]";
  return ::testing::AssertionFailure() << o.str();
}

Series Line(std::vector<double> x, std::vector<double> y) {
  Series s;
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

Panel WithSeries(Series s) {
  Panel p;
  p.series.push_back(std::move(s));
  return p;
}

// The ranges of a figure of panel p alone.
PanelRanges RangesOf(const Panel& p) {
  Figure f;
  f.panels.push_back(p);
  const std::vector<PanelRanges> r = ComputeRanges(f);
  EXPECT_EQ(r.size(), 1u);
  return r.empty() ? PanelRanges{} : r[0];
}

TEST(ComputeRanges, LinePadsYByFivePercentAndXNotAtAll) {
  const PanelRanges r = RangesOf(WithSeries(Line({0, 2, 10}, {2, 3, 4})));
  EXPECT_TRUE(IsRange(r.x, 0, 10));
  EXPECT_TRUE(IsRange(r.y, 1.9, 4.1));  // width 2: 0.1 each side
}

TEST(ComputeRanges, MarkersErrorBarsAndStepsPadXByFourPercent) {
  Series markers = Line({0, 10}, {2, 4});
  markers.markers = true;
  Series symbols = Line({0, 10}, {2, 4});
  symbols.markers_only = true;
  Series steps = Line({0, 10}, {2, 4});
  steps.steps = true;
  Series bars = Line({0, 10}, {2, 4});
  bars.y_lo = {1, 3};
  bars.y_hi = {3, 6};
  for (const Series& s : {markers, symbols, steps, bars}) {
    EXPECT_TRUE(IsRange(RangesOf(WithSeries(s)).x, -0.4, 10.4));  // width 10: 0.4 each side
  }
  // The bars span [1, 6]: 0.25 each side.
  EXPECT_TRUE(IsRange(RangesOf(WithSeries(bars)).y, 0.75, 6.25));
}

TEST(ComputeRanges, EqualAspectPadsXByThreePercent) {
  Series s = Line({0, 10}, {2, 4});
  s.markers = true;
  Panel p = WithSeries(s);
  p.equal_aspect = true;
  EXPECT_TRUE(IsRange(RangesOf(p).x, -0.3, 10.3));
}

TEST(ComputeRanges, LogYTakesLog10AndLeavesOutValuesNotPositive) {
  Panel p = WithSeries(Line({1, 2, 3, 4, 5}, {0.1, 1000, 0, -5, kNaN}));
  p.log_y = true;
  const PanelRanges r = RangesOf(p);
  EXPECT_TRUE(IsRange(r.x, 1, 5));
  EXPECT_TRUE(IsRange(r.y, -1.2, 3.2));  // log10: [-1, 3], width 4: 0.2 each side
}

TEST(ComputeRanges, LogXTakesLog10AndLeavesOutZero) {
  Panel p = WithSeries(Line({0, 1, 10, 1000}, {1, 1, 1, 1}));
  p.log_x = true;
  const PanelRanges r = RangesOf(p);
  EXPECT_TRUE(IsRange(r.x, 0, 3));
  // y all 1: widened by max(1, 0.1) to [0, 2], then 0.05 of 2 each side.
  EXPECT_TRUE(IsRange(r.y, -0.1, 2.1));
}

TEST(ComputeRanges, NonFiniteValuesAreLeftOut) {
  const PanelRanges r = RangesOf(WithSeries(Line({0, 1, 2, 3, kInf}, {1, kNaN, kInf, -kInf, 3})));
  EXPECT_TRUE(IsRange(r.x, 0, 3));
  EXPECT_TRUE(IsRange(r.y, 0.9, 3.1));
}

TEST(ComputeRanges, EmptyPanelsGetTheUnitWindow) {
  for (const Panel& p : {Panel{}, WithSeries(Line({}, {})), WithSeries(Line({kNaN}, {kNaN}))}) {
    const PanelRanges r = RangesOf(p);
    EXPECT_TRUE(IsRange(r.x, 0, 1));
    EXPECT_TRUE(IsRange(r.y, -0.05, 1.05));
  }
}

TEST(ComputeRanges, ConstantValuesAreWidenedByAtLeastOne) {
  // [5, 5] widened by max(1, 0.5) to [4, 6], then 0.05 of 2 each side.
  EXPECT_TRUE(IsRange(RangesOf(WithSeries(Line({0, 1}, {5, 5}))).y, 3.9, 6.1));
  // [0, 0] widened to [-1, 1] (not to a thousandth, which PLplot labels "x10^-3"), then 0.1 each side.
  EXPECT_TRUE(IsRange(RangesOf(WithSeries(Line({0, 1}, {0, 0}))).y, -1.1, 1.1));
  // [40, 40] widened by 0.1 * 40 = 4 to [36, 44], then 0.4 each side.
  EXPECT_TRUE(IsRange(RangesOf(WithSeries(Line({0, 1}, {40, 40}))).y, 35.6, 44.4));
  // A single x, unpadded: [2, 2] widened by 1.
  EXPECT_TRUE(IsRange(RangesOf(WithSeries(Line({2}, {1}))).x, 1, 3));
}

TEST(ComputeRanges, ValuesEqualUpToRoundingAreAConstant) {
  // -495.8 and -495.8 + 1e-11 (a leader's x in the relative frame under a
  // baseline) are 2e-14 of their size apart, below 1e-9: widened by 49.58
  // to [-545.38, -446.22], then 0.05 of 99.16 (4.958) each side.
  const PanelRanges r = RangesOf(WithSeries(Line({0, 1}, {-495.8, -495.8 + 1e-11})));
  EXPECT_NEAR(r.y.lo, -550.338, 1e-9);
  EXPECT_NEAR(r.y.hi, -441.262, 1e-9);
  // 1000 and 1000 + 2e-6 are 2e-9 of their size apart: a range, padded by 1e-7 each side.
  const PanelRanges v = RangesOf(WithSeries(Line({0, 1}, {1000, 1000 + 2e-6})));
  EXPECT_NEAR(v.y.lo, 1000 - 1e-7, 1e-10);
  EXPECT_NEAR(v.y.hi, 1000 + 2.1e-6, 1e-10);
}

TEST(ComputeRanges, HistogramStandsOnZero) {
  Series h = Line({1, 2, 3}, {4, 6});
  h.histogram = true;
  const PanelRanges r = RangesOf(WithSeries(h));
  EXPECT_TRUE(IsRange(r.x, 1, 3));    // bin edges, no room added
  EXPECT_TRUE(IsRange(r.y, 0, 6.3));  // [0, 6] padded by 0.3, then the bottom back to 0
}

TEST(ComputeRanges, HorizontalReferenceLineWidensY) {
  Panel p = WithSeries(Line({0, 10}, {1, 2}));
  p.refs.push_back({false, 5.0, "limit"});
  const PanelRanges r = RangesOf(p);
  EXPECT_TRUE(IsRange(r.x, 0, 10));
  EXPECT_TRUE(IsRange(r.y, 0.8, 5.2));  // [1, 5]: 0.2 each side
}

TEST(ComputeRanges, VerticalReferenceLineBeyondTheDataPadsX) {
  Panel beyond = WithSeries(Line({0, 10}, {1, 2}));
  beyond.refs.push_back({true, 20.0, "span"});
  EXPECT_TRUE(IsRange(RangesOf(beyond).x, -0.8, 20.8));  // [0, 20]: 0.04 of 20 each side
  Panel inside = WithSeries(Line({0, 10}, {1, 2}));
  inside.refs.push_back({true, 5.0, "span"});
  EXPECT_TRUE(IsRange(RangesOf(inside).x, 0, 10));
}

TEST(ComputeRanges, YRangeClipsBeforePadding) {
  Panel p = WithSeries(Line({0, 1}, {-10, 10}));
  p.y_range = std::make_pair(0.0, 5.0);
  EXPECT_TRUE(IsRange(RangesOf(p).y, -0.25, 5.25));
}

TEST(ComputeRanges, YFixedSetsYExactly) {
  Series h = Line({0, 1, 2}, {-10, 200});
  h.histogram = true;
  Panel p = WithSeries(h);
  p.y_fixed = std::make_pair(-3.0, 105.0);
  EXPECT_TRUE(IsRange(RangesOf(p).y, -3, 105));  // the histogram does not move it to 0
  Panel log = WithSeries(Line({0, 1}, {5, 7}));
  log.log_y = true;
  log.y_fixed = std::make_pair(1.0, 100.0);
  EXPECT_TRUE(IsRange(RangesOf(log).y, 0, 2));
}

TEST(ComputeRanges, HeatMapWindowIsOneUnitPerCategory) {
  Panel p = WithSeries(Line({-100, 100}, {-100, 100}));
  p.refs.push_back({true, 500.0, "far"});
  HeatMap h;
  h.x_ticks = {"a", "b", "c"};
  h.y_ticks = {"low", "high"};
  p.heat_map = h;
  const PanelRanges r = RangesOf(p);
  EXPECT_TRUE(IsRange(r.x, -0.5, 2.5));
  EXPECT_TRUE(IsRange(r.y, -0.5, 1.5));
}

TEST(ComputeRanges, PanelsShareTheUnionOfTheirXWindows) {
  Series dots = Line({2, 8}, {1, 2});
  dots.markers = true;
  Figure f;
  f.panels.push_back(WithSeries(Line({0, 10}, {0, 1})));  // x [0, 10], no room added
  f.panels.push_back(WithSeries(dots));                   // x [2, 8] + 0.04 of 6: [1.76, 8.24]
  f.panels.push_back(Panel{});                            // no x value: not in the union
  std::vector<PanelRanges> r = ComputeRanges(f);
  ASSERT_EQ(r.size(), 3u);
  for (const PanelRanges& w : r) EXPECT_TRUE(IsRange(w.x, 0, 10));
  EXPECT_TRUE(IsRange(r[2].y, -0.05, 1.05));  // y stays each panel's own
  // A vertical line beyond a panel's data widens every panel: [1.76, 8.24]
  // and [0, 20] + 0.04 of 20 each side.
  f.panels[0] = Panel{};
  f.panels[2] = WithSeries(Line({0, 10}, {0, 1}));
  f.panels[2].refs.push_back({true, 20.0, "end"});
  r = ComputeRanges(f);
  for (const PanelRanges& w : r) EXPECT_TRUE(IsRange(w.x, -0.8, 20.8));
  // Panels without any x value keep the unit window.
  Figure empty;
  empty.panels.resize(2);
  for (const PanelRanges& w : ComputeRanges(empty)) EXPECT_TRUE(IsRange(w.x, 0, 1));
}

TEST(ComputeRanges, CategoricalXIsOneUnitPerCategoryInEveryPanel) {
  Series share = Line({0, 1, 2}, {10, 50, 90});
  share.markers = true;
  Panel top = WithSeries(share);
  top.x_ticks = {"sng", "pd_slot", "consensus"};
  Panel bottom;  // no median at all: the note's panel
  bottom.x_ticks = top.x_ticks;
  Figure f;
  f.panels = {top, bottom};
  const std::vector<PanelRanges> r = ComputeRanges(f);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_TRUE(IsRange(r[0].x, -0.5, 2.5));
  EXPECT_TRUE(IsRange(r[1].x, -0.5, 2.5));
  // A heat map beside them keeps its own window.
  Panel heat;
  heat.heat_map = HeatMap{{"a", "b"}, {"c"}, {1, 2}, {}, ""};
  f.panels.push_back(heat);
  EXPECT_TRUE(IsRange(ComputeRanges(f)[2].x, -0.5, 1.5));
}

TEST(TickLabelWidth, IsTheWidestFixedPointLabel) {
  // [-1.1e-3, 1.1e-3]: step 5e-4, four decimals: "-0.0010".
  EXPECT_EQ(TickLabelWidth_chars(-1.1e-3, 1.1e-3, false), 7.0);
  // [-1.1, 1.1]: step 0.5: "-1.0".
  EXPECT_EQ(TickLabelWidth_chars(-1.1, 1.1, false), 4.0);
  // [0, 50000]: step 10000, no decimals: "50000", not "5" and a multiplier.
  EXPECT_EQ(TickLabelWidth_chars(0, 50000, false), 5.0);
  // A log axis over 10^-1.2 to 10^3.2: "10", a one-digit exponent and its sign at 0.7.
  EXPECT_NEAR(TickLabelWidth_chars(-1.2, 3.2, true), 3.4, 1e-12);
  EXPECT_EQ(TickLabelWidth_chars(1, 1, false), 3.0);
}

TEST(YLabelOffset, ClearsTheWidestTickLabelOfAnyPanel) {
  Figure f;
  f.panels.resize(2);
  // 4.2 at the least; "-1.0" (4 characters) asks 1.8 + 0.77 * 4 = 4.88.
  EXPECT_NEAR(YLabelOffset_chars(f, {{{0, 1}, {0, 1}}, {{0, 1}, {0, 1}}}), 4.2, 1e-12);
  EXPECT_NEAR(YLabelOffset_chars(f, {{{0, 1}, {0, 1}}, {{0, 1}, {-1.1, 1.1}}}), 4.88, 1e-12);
  // A heat map's categories: "consensus", 9 characters: 1.8 + 6.93.
  f.panels[0].heat_map = HeatMap{{"a"}, {"sng", "consensus"}, {1, 2}, {}, ""};
  EXPECT_NEAR(YLabelOffset_chars(f, {{{0, 1}, {0, 1}}, {{0, 1}, {0, 1}}}), 8.73, 1e-12);
}

TEST(PlotLeftEdge, MovesRightOnlyWhenTheYLabelWouldLeaveThePage) {
  // A 1500 px page with 26.25 px characters: 0.0175 of its width.
  // 4.88 + 0.7 = 5.58 characters and 0.01: 0.10765, inside kPlotLeft = 0.11.
  EXPECT_DOUBLE_EQ(PlotLeftEdge(4.88, 0.0175), 0.11);
  // 8.73 + 0.7 = 9.43 characters: 0.165025 + 0.01.
  EXPECT_NEAR(PlotLeftEdge(8.73, 0.0175), 0.175025, 1e-12);
}

TEST(ComputeRanges, OneWindowPerPanelInOrder) {
  Figure f;
  f.panels.push_back(WithSeries(Line({0, 10}, {0, 20})));
  f.panels.push_back(WithSeries(Line({0, 10}, {100, 140})));
  const std::vector<PanelRanges> r = ComputeRanges(f);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_TRUE(IsRange(r[0].y, -1, 21));
  EXPECT_TRUE(IsRange(r[1].y, 98, 142));
  EXPECT_TRUE(ComputeRanges(Figure{}).empty());
}

TEST(SeriesColorIndex, CountsFromSixteenAndStartsAgainAfter254) {
  EXPECT_EQ(SeriesColorIndex(0), 16);
  EXPECT_EQ(SeriesColorIndex(5), 21);
  EXPECT_EQ(SeriesColorIndex(238), 254);
  EXPECT_EQ(SeriesColorIndex(239), 16);
  EXPECT_EQ(SeriesColorIndex(240), 17);
  EXPECT_EQ(SeriesColorIndex(478), 16);
}

Series Labelled(const std::string& label, LineStyle style = LineStyle::kSolid) {
  Series s = Line({0, 1}, {0, 1});
  s.label = label;
  s.style = style;
  return s;
}

Figure FigureOf(std::vector<Series> first_panel) {
  Figure f;
  Panel p;
  p.series = std::move(first_panel);
  f.panels.push_back(p);
  return f;
}

TEST(CollectLegend, FirstPanelsLabelledSeriesInOrder) {
  Figure f = FigureOf({Labelled("a"), Labelled(""), Labelled("b", LineStyle::kDashed),
                       Labelled("a", LineStyle::kDotted)});
  Panel second;
  second.series = {Labelled("c")};
  f.panels.push_back(second);
  const std::vector<LegendEntry> raster = CollectLegend(f, false);
  ASSERT_EQ(raster.size(), 3u);  // "c" is in the second panel only; the repeated "a" stays
  EXPECT_EQ(raster[0].text, "a");
  EXPECT_EQ(raster[1].text, "b");
  EXPECT_EQ(raster[2].text, "a");
  // The colours of series 0, 2 and 3: the unlabelled series 1 has 17.
  EXPECT_EQ(raster[0].color, 16);
  EXPECT_EQ(raster[1].color, 18);
  EXPECT_EQ(raster[2].color, 19);
  EXPECT_EQ(raster[0].style, LineStyle::kSolid);
  EXPECT_EQ(raster[1].style, LineStyle::kDashed);
  EXPECT_EQ(raster[2].style, LineStyle::kDotted);
  for (const LegendEntry& e : raster) {
    EXPECT_TRUE(e.sample_line);
    EXPECT_EQ(e.line_width, 2.0);
  }
  for (const LegendEntry& e : CollectLegend(f, true)) EXPECT_EQ(e.line_width, 1.0);
}

TEST(CollectLegend, EmptyWithoutLegendOrLabels) {
  Figure off = FigureOf({Labelled("a")});
  off.legend = false;
  EXPECT_TRUE(CollectLegend(off, false).empty());
  EXPECT_TRUE(CollectLegend(Figure{}, false).empty());
  EXPECT_TRUE(CollectLegend(FigureOf({Labelled(""), Labelled("")}), false).empty());
}

std::vector<Series> Numbered(int n) {
  std::vector<Series> s;
  for (int i = 0; i < n; ++i) s.push_back(Labelled("u" + std::to_string(i)));
  return s;
}

TEST(CollectLegend, FourteenSeriesAreAllListed) {
  ASSERT_EQ(kMaxLegendLines, 14);
  const std::vector<LegendEntry> l = CollectLegend(FigureOf(Numbered(14)), false);
  ASSERT_EQ(l.size(), 14u);
  EXPECT_EQ(l.back().text, "u13");
  EXPECT_TRUE(l.back().sample_line);
  EXPECT_EQ(l.back().color, 29);
}

TEST(CollectLegend, MoreEndWithTheirCount) {
  const std::vector<LegendEntry> l = CollectLegend(FigureOf(Numbered(20)), false);
  ASSERT_EQ(l.size(), 14u);
  for (int i = 0; i < 13; ++i) {
    EXPECT_EQ(l[i].text, "u" + std::to_string(i));
    EXPECT_EQ(l[i].color, 16 + i);
    EXPECT_TRUE(l[i].sample_line);
  }
  EXPECT_EQ(l[13].text, "... 20 series in all");
  EXPECT_FALSE(l[13].sample_line);
  EXPECT_EQ(l[13].color, kAxisColor);
  EXPECT_EQ(l[13].style, LineStyle::kSolid);
  EXPECT_EQ(l[13].line_width, 1.0);
}

// A PDF's /CreationDate is SOURCE_DATE_EPOCH when set (1700000000 is
// 2023-11-14 22:13:20 UTC), else the epoch: the same figure gives the same
// bytes run to run, as the PNGs and SVGs do.
TEST(PlotFigure, PdfsAreTheSameBytesRunToRun) {
  const test::TempDir dir("pdf_date");
  Figure f;
  f.name = "line";
  f.panels.push_back(WithSeries(Line({0, 1, 2}, {1, 3, 2})));
  auto pdf_text = [&] {
    PlotFigure(f, dir.path(), {Format::kPdf});
    return test::Slurp(dir / "line.pdf");
  };
  unsetenv("SOURCE_DATE_EPOCH");
  const std::string first = pdf_text();
  EXPECT_NE(first.find("/CreationDate (D:19700101000000Z)"), std::string::npos);
  sleep(1);  // a date from the clock would differ by now
  EXPECT_EQ(pdf_text(), first);
  setenv("SOURCE_DATE_EPOCH", "1700000000", 1);
  const std::string stamped = pdf_text();
  unsetenv("SOURCE_DATE_EPOCH");
  EXPECT_NE(stamped.find("/CreationDate (D:20231114221320Z)"), std::string::npos);
  EXPECT_EQ(stamped.size(), first.size()) << "the date keeps its length: the cross-reference offsets stay right";
  // Whatever the local time zone (cairo writes its offset after the date).
  setenv("TZ", "Asia/Tokyo", 1);
  tzset();
  EXPECT_EQ(pdf_text(), first);
  unsetenv("TZ");
  tzset();
  // Out of the four-digit year, overflowing, signed or padded: bad input, nothing written.
  for (const char* bad : {"253402300800", "99999999999999999999", "-1", " 123", "123abc", "0x10"}) {
    setenv("SOURCE_DATE_EPOCH", bad, 1);
    std::filesystem::remove(dir / "line.pdf");
    EXPECT_THROW(PlotFigure(f, dir.path(), {Format::kPdf}), BadInput) << bad;
    EXPECT_FALSE(std::filesystem::exists(dir / "line.pdf")) << bad;
  }
  unsetenv("SOURCE_DATE_EPOCH");
}

}  // namespace
}  // namespace uavform::figures
