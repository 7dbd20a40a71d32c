#pragma once
/// @file plot_layout.hpp
/// What figure_plot.cpp decides before it draws, computed without PLplot so
/// that it can be tested on its own: each panel's axis ranges, where the y
/// labels go and how far the plots keep from the page's left edge, and the
/// legend's entries. figure_plot.cpp defines these functions (its drawing
/// code uses them); nothing here calls PLplot.

#include <cstddef>
#include <string>
#include <vector>

#include "figures/figure_data.hpp"

namespace uavform::figures {

/// PLplot cmap0 index of the axes, the text and the legend's note.
inline constexpr int kAxisColor = 1;
/// cmap0 indices kFirstSeriesColor to kLastSeriesColor are the series' colours.
inline constexpr int kFirstSeriesColor = 16;
inline constexpr int kLastSeriesColor = 254;

/// cmap0 index of the n-th series of a figure (0-based, counted over its
/// panels in order): kFirstSeriesColor + n, starting again at
/// kFirstSeriesColor after kLastSeriesColor.
int SeriesColorIndex(size_t n);

/// A panel value on its plotted axis: log10(max(v, 1e-12)) on a log y axis,
/// log10(max(v, 1e-300)) on a log x axis, v on a linear one.
double PlottedY(const Panel& p, double v);
double PlottedX(const Panel& p, double v);

/// An axis's window, [lo, hi] in plotted coordinates (log10 of the value on a log axis).
struct AxisRange {
  double lo = 0, hi = 1;
};
struct PanelRanges {
  AxisRange x, y;
};

/// The window of each panel of f, in panel order:
///  - a heat map: [-0.5, n - 0.5] on each axis, n its number of categories;
///  - otherwise the extent of the finite plotted values: the series' x on
///    the x axis; their y, y_lo and y_hi, and a histogram's base (plotted
///    0: the value 1 on a log axis) on the y axis; a horizontal reference
///    line's value on y, a vertical one's on x. Values <= 0 are left out on
///    a log axis.
///  - then y is clipped to Panel::y_range, and both axes are padded: an
///    empty range becomes [0, 1]; a range narrower than
///    1e-9 max(1, |lo|, |hi|) (a constant, up to rounding) is widened by
///    max(1, 0.1 |hi|) on each side (a constant 0 becomes [-1, 1]); then
///    each end moves out by a share of the width: on y 0.05; on x 0.03
///    with equal_aspect, else 0.04 when a series has markers, error bars or
///    steps, or a vertical reference line lies beyond the series' x, else 0.
///  - Panel::y_fixed then sets y exactly; a histogram on a linear y axis
///    without y_fixed gets y.lo = 0 (its bars stand on the frame).
///  - a categorical x axis (Panel::x_ticks, n names) is [-0.5, n - 0.5],
///    whatever the data.
///  - the panels of series share one x axis (only the last is numbered):
///    each gets the union of the x windows of those that have an x value
///    (a series' or a vertical line's) or a categorical axis; when none
///    has, each keeps its own.
std::vector<PanelRanges> ComputeRanges(const Figure& f);

/// Left edge of the plots, as a fraction of the page width, when the y labels fit beside them.
inline constexpr double kPlotLeft = 0.11;

/// Characters in the widest y tick label PLplot prints for [lo, hi] (fixed
/// point, never with a "(x10^k)" multiplier): on a log axis "10" and an
/// exponent, on a linear one the multiples of a 1-2-5 step of about a sixth
/// of the range, to that step's decimals; 3 for an empty or non-finite range.
double TickLabelWidth_chars(double lo, double hi, bool log_axis);

/// Distance of the panels' y labels from their axes, in character heights:
/// one for all panels, so that the labels line up, clear of the widest tick
/// labels of any panel (ranges: ComputeRanges(f)): max(4.2, 1.8 + 0.77 w),
/// w the widest TickLabelWidth_chars over the panels (for a heat map the
/// longest category name, in characters).
double YLabelOffset_chars(const Figure& f, const std::vector<PanelRanges>& ranges);

/// Left edge of the plots (fraction of the page width) that keeps the y
/// labels inside the page: kPlotLeft, or more when a label, whose far side
/// is y_label_offset_chars + 0.7 character heights from the axis, would come
/// within 0.01 of the page's width of its left edge:
/// max(kPlotLeft, (y_label_offset_chars + 0.7) char_height_frac + 0.01).
/// char_height_frac is the character height as a fraction of the page width.
double PlotLeftEdge(double y_label_offset_chars, double char_height_frac);

/// One line of the legend.
struct LegendEntry {
  std::string text;
  bool sample_line = true;  ///< a line sample before the text (false: the text alone)
  int color = kAxisColor;   ///< cmap0 index of the sample (the series' SeriesColorIndex)
  LineStyle style = LineStyle::kSolid;
  double line_width = 1.0;  ///< PLplot line width of the sample
};

/// The legend of f: one entry per labelled series of the first panel (the
/// panels of a figure share their series), in series order, labels repeated
/// as they come; the sample has the series' colour index and style and the
/// series' line width (1.0 on vector pages, 2.0 on raster ones). With more
/// than kMaxLegendLines (figure_plot.hpp) labelled series: the first
/// kMaxLegendLines - 1, then a text-only entry "... N series in all"
/// (kAxisColor, solid, width 1.0). Empty when f has no legend
/// (Figure::legend) or no labelled series in its first panel.
std::vector<LegendEntry> CollectLegend(const Figure& f, bool vector);

}  // namespace uavform::figures
