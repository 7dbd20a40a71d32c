#include "figures/figure_plot.hpp"
#include "figures/plot_layout.hpp"
#include "io/bad_input.hpp"

#include "io/atomic_write.hpp"
#include "io/interrupt.hpp"

#include <fcntl.h>
#include <plplot/plstream.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <mutex>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <stdexcept>

namespace uavform::figures {
namespace {

namespace fs = std::filesystem;

// PLplot's own messages never reach the user: it reports a failed
// operation through plabort() and a fatal error through plexit(), and both
// print to stderr unless handlers are installed. plabort() calls the abort
// handler, then stores its text in the stream's error buffer (plsError)
// instead of printing it; the figure is then abandoned with that message.
// plexit() prints and exits unless its handler does not return, so the
// handler throws (PLplot's C frames have unwind tables on Debian's amd64
// builds); it is reached only for fatal conditions (out of memory, a
// missing driver), the output file being ours (plsfile).
thread_local std::string t_plplot_abort;  // the first plabort() message of the figure being drawn

void RecordPlplotAbort(PLCHAR_VECTOR message) {
  if (t_plplot_abort.empty()) t_plplot_abort = message && *message ? message : "unknown error";
}
int ThrowOnPlplotExit(PLCHAR_VECTOR message) {
  throw std::runtime_error(std::string("PLplot: ") + (message && *message ? message : "fatal error"));
}

// A PLplot message as one line.
std::string OneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  while (!s.empty() && s.front() == ' ') s.erase(0, 1);
  return s;
}

// PLplot prints its warnings (plwarn(): "plwind: Invalid window limits")
// straight to stderr, with no handler to install. While it draws, file
// descriptor 2 goes to an anonymous file instead; what PLplot said there
// fails the figure (a warning means PLplot changed what it was asked to
// draw). The figures are drawn on one thread, and nothing else of uavform
// writes to stderr meanwhile.
class StderrCapture {
 public:
  StderrCapture() {
    std::fflush(stderr);
    file_ = ::memfd_create("uavform-plplot-stderr", MFD_CLOEXEC);
    saved_ = file_ >= 0 ? ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 3) : -1;
    if (saved_ < 0 || ::dup2(file_, STDERR_FILENO) < 0) {
      throw std::runtime_error(std::string("PlotFigure(): cannot capture PLplot's messages: ") + std::strerror(errno));
    }
  }
  ~StderrCapture() { Restore(); }
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;

  /// Puts stderr back; returns what was written meanwhile.
  std::string Restore() {
    std::string text;
    if (saved_ < 0) return text;
    std::fflush(stderr);
    ::dup2(saved_, STDERR_FILENO);
    ::close(saved_);
    saved_ = -1;
    char buf[4096];
    ssize_t n;
    off_t at = 0;
    while (text.size() < 65536 && (n = ::pread(file_, buf, sizeof buf, at)) > 0) {
      text.append(buf, static_cast<size_t>(n));
      at += n;
    }
    ::close(file_);
    file_ = -1;
    return text;
  }

 private:
  int file_ = -1, saved_ = -1;
};

// What PLplot printed, without its banners, as one line.
std::string PlplotSaid(const std::string& text) {
  std::string o;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = OneLine(text.substr(start, end - start));
    if (!line.empty() && line.rfind("***", 0) != 0) o += (o.empty() ? "" : "; ") + line;
    start = end + 1;
  }
  return o.size() > 600 ? o.substr(0, 600) + "..." : o;
}

// The stdio stream PLplot's cairo drivers write the figure to (plsfile).
// They ignore write and close errors, which would commit a truncated
// figure on a full disk; this stream, over our own descriptor, records
// the first error so that it fails the figure instead.
class PlotOutput {
 public:
  PlotOutput(const fs::path& tmp, std::string who, fs::path shown) : who_(std::move(who)), shown_(std::move(shown)) {
    cookie_ = std::make_unique<Cookie>();
    cookie_->fd = ::open(tmp.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (cookie_->fd < 0) Fail(errno);
    const cookie_io_functions_t io{nullptr, &Write, nullptr, &Close};
    file_ = ::fopencookie(cookie_.get(), "w", io);
    if (!file_) {
      const int err = errno;
      ::close(cookie_->fd);
      Fail(err);
    }
  }
  ~PlotOutput() {
    if (file_ && !cookie_->closed) std::fclose(file_);
  }
  PlotOutput(const PlotOutput&) = delete;
  PlotOutput& operator=(const PlotOutput&) = delete;

  FILE* file() const { return file_; }

  /// After PLplot has finished: closes the stream if PLplot did not, and
  /// throws with the first write or close error.
  void Finish() {
    if (!cookie_->closed) std::fclose(file_);
    if (cookie_->error) Fail(cookie_->error);
  }

 private:
  struct Cookie {
    int fd = -1;
    int error = 0;
    bool closed = false;
  };
  static ssize_t Write(void* c, const char* buf, size_t size) {
    auto* k = static_cast<Cookie*>(c);
    size_t off = 0;
    while (off < size) {
      const ssize_t n = ::write(k->fd, buf + off, size - off);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        if (!k->error) k->error = n < 0 ? errno : EIO;
        return 0;  // fopencookie: 0 is an error
      }
      off += static_cast<size_t>(n);
    }
    return static_cast<ssize_t>(size);
  }
  static int Close(void* c) {
    auto* k = static_cast<Cookie*>(c);
    k->closed = true;
    if (::close(k->fd) != 0 && !k->error) k->error = errno;
    return k->error ? -1 : 0;
  }
  [[noreturn]] void Fail(int err) const {
    throw std::runtime_error(who_ + ": cannot write " + shown_.string() + ": " + std::strerror(err));
  }

  std::string who_;
  fs::path shown_;
  std::unique_ptr<Cookie> cookie_;
  FILE* file_ = nullptr;
};

int Style(LineStyle s) { return s == LineStyle::kSolid ? 1 : (s == LineStyle::kDashed ? 3 : 2); }

// PLplot width of a series' line (and of its legend sample).
double SeriesLineWidth(bool vector) { return vector ? 1.0 : 2.0; }

// The extent of the finite values added; empty (hi < lo) until one is.
struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool Empty() const { return !(hi >= lo); }
  void Pad(double frac) {
    if (Empty()) lo = 0, hi = 1;
    // A constant (up to rounding) gets a window of its own size, at least [v - 1, v + 1].
    if (hi - lo < 1e-9 * std::max({1.0, std::abs(lo), std::abs(hi)})) {
      const double d = std::max(1.0, std::abs(hi) * 0.1);
      lo -= d;
      hi += d;
    }
    const double p = (hi - lo) * frac;
    lo -= p;
    hi += p;
  }
};

// The extent of a panel's plotted series x values.
Range SeriesX(const Panel& p) {
  Range r;
  for (const auto& s : p.series) {
    for (double x : s.x) {
      if (!p.log_x || x > 0) r.Add(PlottedX(p, x));
    }
  }
  return r;
}

// The extent of a panel's plotted series y values, their error bars and a
// histogram's base.
Range SeriesY(const Panel& p) {
  Range r;
  for (const auto& s : p.series) {
    for (double y : s.y) {
      if (!p.log_y || y > 0) r.Add(PlottedY(p, y));
    }
    for (const auto* band : {&s.y_lo, &s.y_hi}) {
      for (double y : *band) {
        if (!p.log_y || y > 0) r.Add(PlottedY(p, y));
      }
    }
    if (s.histogram) r.Add(0.0);
  }
  return r;
}

// Extends y over the horizontal reference lines and x over the vertical ones.
void AddRefLines(const Panel& p, Range& x, Range& y) {
  for (const auto& r : p.refs) {
    if (!r.vertical && (!p.log_y || r.value > 0)) y.Add(PlottedY(p, r.value));
    // A vertical marker (the wing span on a histogram) is inside the window.
    if (r.vertical && (!p.log_x || r.value > 0)) x.Add(PlottedX(p, r.value));
  }
}

// The share of the x range added at each end. Markers and error bars at the
// ends would sit on the frame, and so would a staircase's first and last
// steps and a marker beyond the data: a little room.
double XPadding(const Panel& p, bool marker_beyond_data) {
  if (p.equal_aspect) return 0.03;
  bool points = marker_beyond_data;
  for (const auto& s : p.series) points = points || s.markers_only || s.markers || !s.y_lo.empty() || s.steps;
  return points ? 0.04 : 0.0;
}

bool HasHistogram(const Panel& p) {
  return std::any_of(p.series.begin(), p.series.end(), [](const Series& s) { return s.histogram; });
}

// A heat map's window: one unit per category, centred on it.
PanelRanges HeatMapWindow(const HeatMap& h) {
  return {{-0.5, static_cast<double>(h.x_ticks.size()) - 0.5},
          {-0.5, static_cast<double>(h.y_ticks.size()) - 0.5}};
}

// The window of a panel of series (see ComputeRanges), and whether its x
// window is its own (from an x value or categories) rather than the default.
struct SeriesPanelWindow {
  PanelRanges window;
  bool has_x = false;
};

SeriesPanelWindow SeriesWindow(const Panel& p) {
  Range xr = SeriesX(p), yr = SeriesY(p);
  const Range data_x = xr;
  AddRefLines(p, xr, yr);
  const bool has_x = !xr.Empty() || !p.x_ticks.empty();
  const bool marker_beyond_data = xr.lo < data_x.lo || xr.hi > data_x.hi;
  if (p.y_range) {
    yr.lo = std::max(yr.lo, PlottedY(p, p.y_range->first));
    yr.hi = std::min(yr.hi, PlottedY(p, p.y_range->second));
  }
  xr.Pad(XPadding(p, marker_beyond_data));
  yr.Pad(0.05);
  if (p.y_fixed) yr = {PlottedY(p, p.y_fixed->first), PlottedY(p, p.y_fixed->second)};
  // Histogram bars stand on the frame.
  if (!p.log_y && !p.y_fixed && HasHistogram(p)) yr.lo = 0;
  // One unit per category, centred on it.
  if (!p.x_ticks.empty()) xr = {-0.5, static_cast<double>(p.x_ticks.size()) - 0.5};
  return {{{xr.lo, xr.hi}, {yr.lo, yr.hi}}, has_x};
}

}  // namespace

int SeriesColorIndex(size_t n) {
  return kFirstSeriesColor +
         static_cast<int>(n % static_cast<size_t>(kLastSeriesColor - kFirstSeriesColor + 1));
}

double PlottedY(const Panel& p, double v) { return p.log_y ? std::log10(std::max(v, 1e-12)) : v; }
double PlottedX(const Panel& p, double v) { return p.log_x ? std::log10(std::max(v, 1e-300)) : v; }

std::vector<PanelRanges> ComputeRanges(const Figure& f) {
  std::vector<PanelRanges> ranges;
  Range shared_x;  // the union of the x windows of the panels of series that have one
  for (const Panel& p : f.panels) {
    if (p.heat_map) {
      ranges.push_back(HeatMapWindow(*p.heat_map));
      continue;
    }
    const SeriesPanelWindow w = SeriesWindow(p);
    if (w.has_x) shared_x.Add(w.window.x.lo), shared_x.Add(w.window.x.hi);
    ranges.push_back(w.window);
  }
  for (size_t i = 0; i < f.panels.size(); ++i) {
    if (!f.panels[i].heat_map && !shared_x.Empty()) ranges[i].x = {shared_x.lo, shared_x.hi};
  }
  return ranges;
}

std::vector<LegendEntry> CollectLegend(const Figure& f, bool vector) {
  std::vector<LegendEntry> legend;
  if (!f.legend || f.panels.empty()) return legend;
  const std::vector<Series>& series = f.panels[0].series;
  for (size_t k = 0; k < series.size(); ++k) {
    if (series[k].label.empty()) continue;
    legend.push_back(
        {series[k].label, true, SeriesColorIndex(k), series[k].style, SeriesLineWidth(vector)});
  }
  const std::vector<std::string> lines = LegendLines(f);
  if (!lines.empty() && lines.size() < legend.size()) {
    // Too many to tell apart: the first ones and how many there are.
    legend.resize(lines.size() - 1);
    legend.push_back({lines.back(), false, kAxisColor, LineStyle::kSolid, 1.0});
  }
  return legend;
}

// PLplot picks its own step, which this approximates: the error is a
// character at most.
double TickLabelWidth_chars(double lo, double hi, bool log_axis) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return 3.0;
  if (log_axis) {
    const double e = std::max(std::abs(std::floor(lo)), std::abs(std::ceil(hi)));
    const bool negative = std::floor(lo) < 0;
    return 2.0 + 0.7 * ((e >= 10 ? 2.0 : 1.0) + (negative ? 1.0 : 0.0));
  }
  const double raw = (hi - lo) / 6.0;
  const double p10 = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / p10 < 1.5 ? p10 : (raw / p10 < 3.5 ? 2 * p10 : (raw / p10 < 7.5 ? 5 * p10 : 10 * p10));
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  double widest = 0;
  for (double v : {std::ceil(lo / step) * step, std::floor(hi / step) * step}) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", decimals, v == 0.0 ? 0.0 : v);
    widest = std::max(widest, static_cast<double>(std::strlen(b)));
  }
  return widest;
}

// The tick labels start 0.6 character heights from the axis and take about
// 0.77 of one per character (DejaVu Sans digits, measured on the PNGs); the
// label's own glyphs begin 0.4 before its baseline distance, and 0.4 more
// keeps them apart.
double YLabelOffset_chars(const Figure& f, const std::vector<PanelRanges>& ranges) {
  double offset = 4.2;
  for (size_t i = 0; i < f.panels.size(); ++i) {
    const Panel& p = f.panels[i];
    double widest = 0;
    if (p.heat_map) {
      size_t chars = 0;
      for (const auto& t : p.heat_map->y_ticks) chars = std::max(chars, t.size());
      widest = static_cast<double>(chars);
    } else {
      widest = TickLabelWidth_chars(ranges[i].y.lo, ranges[i].y.hi, p.log_y);
    }
    offset = std::max(offset, 1.8 + 0.77 * widest);
  }
  return offset;
}

// A label's glyphs reach about half a character height beyond its
// reference point (PLplot's is at half the height of a capital); brackets
// reach 0.59 (measured on the 1500 x 1000 PNGs: "x (m)" at 4.88 character
// heights ends 5.47 from the axis), and 0.1 more is spare.
double PlotLeftEdge(double y_label_offset_chars, double char_height_frac) {
  const double far_side = (y_label_offset_chars + 0.7) * char_height_frac;
  return std::max(kPlotLeft, far_side + 0.01);
}

namespace {

constexpr int kRefLineColor = 15;  // cmap0 index for the reference line being drawn
constexpr int kFillColor = 14;   // cmap0 index for a histogram's fill
constexpr int kEmptyCellColor = 13;  // cmap0 index for heat-map cells without a value
constexpr int kLightTextColor = 12;  // cmap0 index for text on dark heat-map cells

// The perceptually uniform viridis colour map (matplotlib's), by five of its
// colours, for heat maps: dark blue (low) to yellow (high).
constexpr double kViridis[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};

// Right edge of plots that leave room for a heat map's colour bar and its labels.
constexpr double kHeatMapRight = 0.80;

// Finite values of a heat map, as [lo, hi] (padded when they are all equal).
std::pair<double, double> HeatRange(const HeatMap& h) {
  if (h.range) return *h.range;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : h.values) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (!(hi >= lo)) return {0, 1};
  if (hi - lo < 1e-9 * std::max(1.0, std::abs(hi))) return {lo - 0.5, hi + 0.5};
  return {lo, hi};
}

// Width of a label as PLplot draws it, in widths of a digit: escapes (#d,
// #u, #g, #(nnnn)) take no room of their own, sub- and superscripts are
// drawn at about 0.7 of the size, and DejaVu Sans' narrow glyphs (space,
// brackets, i, l, punctuation) take about half a digit, m and w one and a half.
double VisibleWidth_chars(const std::string& label) {
  double w = 0;
  int level = 0;
  for (size_t i = 0; i < label.size(); ++i) {
    char c = label[i];
    if (c == '#' && i + 1 < label.size()) {
      c = label[++i];
      if (c == 'd') --level;
      if (c == 'u') ++level;
      if (c == '(') {
        while (i < label.size() && label[i] != ')') ++i;
        w += level == 0 ? 1.0 : 0.7;
      }
      continue;  // #g: the next character is drawn as Greek and counted there
    }
    const double glyph = std::strchr(" ()[]il.,:;'|!-", c) ? 0.55 : (c == 'm' || c == 'w' || c == 'M' || c == 'W' ? 1.5 : 1.0);
    w += glyph * (level == 0 ? 1.0 : 0.7);
  }
  return w;
}

// The legend's last line when it cannot list every series.
std::string LegendNote(size_t series) { return "... " + std::to_string(series) + " series in all"; }

// Right edge of the plots (fraction of the page), whose left edge is at
// left, that leaves room for the legend outside them, ending at 0.975 of
// the page. Measured on the 1500 x 1000 PNGs with the right edge at 0.60,
// 0.72 and 0.85: the legend's box ends 0.1 w + 0.050 + 0.0087 n to the
// right of the plots, where w is the plots' width (PLplot sizes the line
// samples and offsets in viewport units) and n the width of the longest
// label (VisibleWidth_chars). The SVGs and PDFs agree to 0.01.
double PlotRightEdge(const Figure& f, double left) {
  for (const auto& p : f.panels) {
    if (p.heat_map) return kHeatMapRight;
  }
  const std::vector<std::string> lines = LegendLines(f);
  double widest = 0;
  for (const auto& l : lines) widest = std::max(widest, VisibleWidth_chars(l));
  if (lines.empty()) return 0.95;
  // right + 0.1 (right - left) + 0.050 + 0.0087 n = 0.975
  return std::clamp((0.975 + 0.1 * left - 0.050 - 0.0087 * widest) / 1.1, 0.6, 0.95);
}

// A line through (xs, ys) in the current colour.
void DrawLine(plstream& pls, const std::vector<PLFLT>& xs, const std::vector<PLFLT>& ys,
              LineStyle style, bool vector) {
  pls.lsty(Style(style));
  pls.width(SeriesLineWidth(vector));
  pls.line(static_cast<PLINT>(xs.size()), xs.data(), ys.data());
  pls.lsty(1);
}

// A histogram: bars filled lightly in the series' colour, then the outline.
void DrawHistogram(plstream& pls, const Series& s, const std::vector<PLFLT>& edges, const Panel& p, bool vector, int color) {
  pls.scol0a(kFillColor, static_cast<int>(255 * s.color.x()), static_cast<int>(255 * s.color.y()),
             static_cast<int>(255 * s.color.z()), 0.3);
  const double base = p.log_y ? PlottedY(p, 1e-12) : 0.0;
  std::vector<PLFLT> ox, oy;
  for (size_t k = 0; k + 1 < edges.size() && k < s.y.size(); ++k) {
    const double top = PlottedY(p, s.y[k]);
    if (s.y[k] > 0) {
      PLFLT bx[4] = {edges[k], edges[k + 1], edges[k + 1], edges[k]}, by[4] = {base, base, top, top};
      pls.col0(kFillColor);
      pls.fill(4, bx, by);
    }
    if (k == 0) ox.push_back(edges[k]), oy.push_back(base);
    ox.push_back(edges[k]);
    oy.push_back(top);
    ox.push_back(edges[k + 1]);
    oy.push_back(top);
  }
  if (ox.empty()) return;
  ox.push_back(ox.back());
  oy.push_back(base);
  pls.col0(color);
  DrawLine(pls, ox, oy, s.style, vector);
}

// A heat map in the current window ([-0.5, nx - 0.5] x [-0.5, ny - 0.5]):
// cells coloured on viridis, a grey cell for no value, the cell texts, the
// categories as tick labels and a colour bar on the right.
void DrawHeatMap(plstream& pls, const HeatMap& h, bool vector, double char_scale) {
  const size_t nx = h.x_ticks.size(), ny = h.y_ticks.size();
  PLFLT pos[5], r[5], g[5], b[5];
  for (int k = 0; k < 5; ++k) {
    pos[k] = k / 4.0;
    r[k] = kViridis[k][0] / 255.0, g[k] = kViridis[k][1] / 255.0, b[k] = kViridis[k][2] / 255.0;
  }
  pls.scmap1n(256);
  pls.scmap1l(true, 5, pos, r, g, b, nullptr);
  pls.scol0a(kEmptyCellColor, 225, 225, 228, 1.0);
  pls.scol0a(kLightTextColor, 255, 255, 255, 1.0);
  const auto [lo, hi] = HeatRange(h);
  for (size_t j = 0; j < ny; ++j) {
    for (size_t i = 0; i < nx; ++i) {
      const size_t c = j * nx + i;
      const double v = c < h.values.size() ? h.values[c] : std::numeric_limits<double>::quiet_NaN();
      const double frac = std::isfinite(v) ? std::clamp((v - lo) / (hi - lo), 0.0, 1.0) : 0.0;
      if (std::isfinite(v)) {
        pls.col1(frac);
      } else {
        pls.col0(kEmptyCellColor);
      }
      PLFLT cx[4] = {i - 0.5, i + 0.5, i + 0.5, i - 0.5}, cy[4] = {j - 0.5, j - 0.5, j + 0.5, j + 0.5};
      pls.fill(4, cx, cy);
      if (c < h.cell_text.size() && !h.cell_text[c].empty()) {
        // Dark text on the light (yellow, green) end of the map, light on the dark end.
        pls.col0(std::isfinite(v) && frac < 0.6 ? kLightTextColor : kAxisColor);
        // One or two lines ("27.3 s\n8/8 conv."), the second smaller.
        const std::string& text = h.cell_text[c];
        const size_t nl = text.find('\n');
        pls.schr(0, 0.85 * char_scale);
        if (nl == std::string::npos) {
          pls.ptex(static_cast<double>(i), static_cast<double>(j) - 0.08, 1, 0, 0.5, text.c_str());
        } else {
          pls.ptex(static_cast<double>(i), static_cast<double>(j) + 0.02, 1, 0, 0.5, text.substr(0, nl).c_str());
          pls.schr(0, 0.65 * char_scale);
          pls.ptex(static_cast<double>(i), static_cast<double>(j) - 0.22, 1, 0, 0.5, text.substr(nl + 1).c_str());
        }
        pls.schr(0, char_scale);
      }
    }
  }
  pls.col0(kAxisColor);
  pls.width(vector ? 0.6 : 1.0);
  pls.box("bc", 0.0, 0, "bc", 0.0, 0);
  for (size_t i = 0; i < nx; ++i) pls.mtex("b", 1.4, (i + 0.5) / nx, 0.5, h.x_ticks[i].c_str());
  for (size_t j = 0; j < ny; ++j) pls.mtex("lv", 0.7, (j + 0.5) / ny, 1.0, h.y_ticks[j].c_str());
  // The colour bar.
  PLFLT bar_w = 0, bar_h = 0;
  PLINT label_opts[1] = {PL_COLORBAR_LABEL_RIGHT};
  const char* labels[1] = {h.value_label.c_str()};
  const char* axis_opts[1] = {"bcvtm"};
  PLFLT ticks[1] = {0.0};
  PLINT sub_ticks[1] = {0};
  PLINT n_values[1] = {2};
  PLFLT range[2] = {lo, hi};
  const PLFLT* values[1] = {range};
  pls.colorbar(&bar_w, &bar_h, PL_COLORBAR_GRADIENT, PL_POSITION_RIGHT | PL_POSITION_OUTSIDE, 0.03, 0.0, 0.04, 0.9, 0, kAxisColor, 1,
               0.0, 0.0, 0, 0.0, 1, label_opts, labels, 1, axis_opts, ticks, sub_ticks, n_values, values);
}

// The page, in fractions of its width and height: the plots from left to
// right (the right margin holds the legend or a colour bar), the panels
// stacked from top down to bottom, gap apart, each panel_height high.
struct PageLayout {
  double left = kPlotLeft, right = 0.95, top = 0.91, bottom = 0.105, gap = 0.025;
  double panel_height = 0;
};

// The layout of f with the plots' left edge at left.
PageLayout LayOutPage(const Figure& f, double left) {
  PageLayout l;
  l.left = left;
  l.right = PlotRightEdge(f, l.left);
  const size_t np = f.panels.size();
  l.panel_height = (l.top - l.bottom - l.gap * (np - 1)) / np;
  return l;
}

// Panel i's viewport on the page and its window w.
void SetPanelWindow(plstream& pls, const PageLayout& l, size_t i, const Panel& p,
                    const PanelRanges& w) {
  const double y1 = l.top - i * (l.panel_height + l.gap), y0 = y1 - l.panel_height;
  if (p.equal_aspect) {
    pls.vpas(l.left, l.right, y0, y1, (w.y.hi - w.y.lo) / (w.x.hi - w.x.lo));
  } else {
    pls.vpor(l.left, l.right, y0, y1);
  }
  pls.wind(w.x.lo, w.x.hi, w.y.lo, w.y.hi);
}

// A panel's axes in window w: the x axis numbered (under the last panel
// only) or, when categorical, one tick per category with its name; linear
// axes in fixed point ("f"), never with a "(x10^k)" multiplier, which
// PLplot would put over the panel above.
void DrawAxes(plstream& pls, const Panel& p, const PanelRanges& w, bool last) {
  const char* y_opt = p.log_y ? "bcnstvl" : "bcnstvf";
  if (!p.x_ticks.empty()) {
    pls.box("bct", 1.0, 1, y_opt, 0.0, 0);
    const size_t n = p.x_ticks.size();
    for (size_t k = 0; last && k < n; ++k) {
      const double at = (static_cast<double>(k) - w.x.lo) / (w.x.hi - w.x.lo);
      pls.mtex("b", 1.4, at, 0.5, p.x_ticks[k].c_str());
    }
    return;
  }
  const char* x_opt = last ? (p.log_x ? "bcnstl" : "bcnstf") : (p.log_x ? "bcstl" : "bcst");
  pls.box(x_opt, 0.0, 0, y_opt, 0.0, 0);
}

// Panel i's frame in window w: its axes or its heat map, its note, its y
// label, the x label under the last panel and the title over the first.
void DrawPanelFrame(plstream& pls, const Figure& f, size_t i, const PanelRanges& w,
                    double y_label_disp, bool vector, double char_scale) {
  const Panel& p = f.panels[i];
  const bool last = i + 1 == f.panels.size();
  pls.col0(kAxisColor);
  pls.width(vector ? 0.6 : 1.0);
  if (p.heat_map) {
    DrawHeatMap(pls, *p.heat_map, vector, char_scale);
  } else {
    DrawAxes(pls, p, w, last);
  }
  if (!p.note.empty()) {
    pls.ptex(0.5 * (w.x.lo + w.x.hi), 0.5 * (w.y.lo + w.y.hi), 1, 0, 0.5, p.note.c_str());
  }
  pls.mtex("l", y_label_disp, 0.5, 0.5, p.y_label.c_str());
  if (last) pls.mtex("b", 3.1, 0.5, 0.5, (p.x_label.empty() ? f.x_label : p.x_label).c_str());
  if (i == 0) pls.mtex("t", 1.2, 0.5, 0.5, f.title.c_str());
}

// A reference line across window w with its label; a horizontal one outside
// the window is left out.
void DrawRefLine(plstream& pls, const Panel& p, const RefLine& r, const PanelRanges& w,
                 bool vector) {
  const AxisRange &xr = w.x, &yr = w.y;
  pls.scol0a(kRefLineColor, static_cast<int>(255 * r.color.x()),
             static_cast<int>(255 * r.color.y()), static_cast<int>(255 * r.color.z()), 1.0);
  pls.col0(kRefLineColor);
  pls.lsty(Style(r.style));
  pls.width(vector ? 0.8 : 1.5);
  if (r.vertical) {
    const double x = PlottedX(p, r.value);
    pls.join(x, yr.lo, x, yr.hi);
    if (!r.label.empty()) pls.ptex(x + 0.008 * (xr.hi - xr.lo), yr.hi - 0.07 * (yr.hi - yr.lo), 1, 0, 0.0, r.label.c_str());
  } else if (!p.log_y || r.value > 0) {
    const double y = PlottedY(p, r.value);
    if (y < yr.lo || y > yr.hi) return;
    pls.join(xr.lo, y, xr.hi, y);
    // Label above the line in the lower half of the panel, below it in the upper half.
    const double dy = (y > 0.5 * (yr.lo + yr.hi) ? -0.09 : 0.03) * (yr.hi - yr.lo);
    if (!r.label.empty() && r.label_left) {
      pls.ptex(xr.lo + 0.01 * (xr.hi - xr.lo), y + dy, 1, 0, 0.0, r.label.c_str());
    } else if (!r.label.empty()) {
      pls.ptex(xr.hi - 0.01 * (xr.hi - xr.lo), y + dy, 1, 0, 1.0, r.label.c_str());
    }
  }
}

// Values on a panel's plotted y or x axis.
std::vector<PLFLT> ToPlottedY(const Panel& p, const std::vector<double>& v) {
  std::vector<PLFLT> o(v.size());
  std::transform(v.begin(), v.end(), o.begin(), [&](double y) { return PlottedY(p, y); });
  return o;
}
std::vector<PLFLT> ToPlottedX(const Panel& p, const std::vector<double>& v) {
  std::vector<PLFLT> o(v.size());
  std::transform(v.begin(), v.end(), o.begin(), [&](double x) { return PlottedX(p, x); });
  return o;
}

// A filled-circle symbol at each (xs, ys).
void DrawMarkers(plstream& pls, const std::vector<PLFLT>& xs, const std::vector<PLFLT>& ys,
                 double char_scale) {
  pls.schr(0, char_scale);
  pls.poin(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), 17);
}

// Error bars at xs from s.y_lo to s.y_hi, with end caps.
void DrawErrorBars(plstream& pls, const Panel& p, const Series& s, const std::vector<PLFLT>& xs,
                   bool vector) {
  const std::vector<PLFLT> lo = ToPlottedY(p, s.y_lo), hi = ToPlottedY(p, s.y_hi);
  pls.width(vector ? 0.8 : 1.5);
  pls.smin(0, 1.6);  // the bars' end caps
  pls.erry(static_cast<PLINT>(xs.size()), xs.data(), lo.data(), hi.data());
  pls.smin(0, 1.0);
}

struct Path {
  std::vector<PLFLT> x, y;
};

// A staircase through (xs, ys) from x_lo (at the first level) to x_hi (at
// the last), as an ECDF holds beyond its data.
Path StaircasePath(const std::vector<PLFLT>& xs, const std::vector<PLFLT>& ys, double x_lo,
                   double x_hi) {
  Path s;
  if (!xs.empty()) s.x.push_back(x_lo), s.y.push_back(ys.front());
  for (size_t k = 0; k < xs.size(); ++k) {
    if (k > 0) s.x.push_back(xs[k]), s.y.push_back(ys[k - 1]);
    s.x.push_back(xs[k]);
    s.y.push_back(ys[k]);
  }
  if (!xs.empty()) s.x.push_back(x_hi), s.y.push_back(ys.back());
  return s;
}

// Series s of panel p in cmap0 colour `color`, clipped to the window w by PLplot.
void DrawSeries(plstream& pls, const Panel& p, const Series& s, const PanelRanges& w, int color,
                bool vector, double char_scale) {
  pls.scol0a(color, static_cast<int>(255 * s.color.x()), static_cast<int>(255 * s.color.y()),
             static_cast<int>(255 * s.color.z()), 1.0);
  pls.col0(color);
  const std::vector<PLFLT> xs = ToPlottedX(p, s.x), ys = ToPlottedY(p, s.y);
  if (s.histogram) {
    DrawHistogram(pls, s, xs, p, vector, color);
  } else if (s.steps) {
    const Path stairs = StaircasePath(xs, ys, w.x.lo, w.x.hi);
    DrawLine(pls, stairs.x, stairs.y, s.style, vector);
  } else if (!s.y_lo.empty() || s.markers) {
    if (!s.y_lo.empty()) DrawErrorBars(pls, p, s, xs, vector);
    if (!s.markers_only) DrawLine(pls, xs, ys, s.style, vector);
    DrawMarkers(pls, xs, ys, char_scale);
  } else if (s.markers_only && !s.symbol.empty()) {
    pls.schr(0, s.symbol_scale * char_scale);
    pls.string(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), s.symbol.c_str());
    pls.schr(0, char_scale);
  } else if (s.markers_only) {
    DrawMarkers(pls, xs, ys, char_scale);
  } else {
    DrawLine(pls, xs, ys, s.style, vector);
  }
}

// Panel i of f in its place l on the page, in window w: the frame, the
// reference lines, then the series, coloured on from the series_before
// series of the panels above it.
void DrawPanel(plstream& pls, const Figure& f, size_t i, const PageLayout& l, const PanelRanges& w,
               double y_label_disp, size_t series_before, bool vector, double char_scale) {
  const Panel& p = f.panels[i];
  SetPanelWindow(pls, l, i, p, w);
  DrawPanelFrame(pls, f, i, w, y_label_disp, vector, char_scale);
  const auto refs = [&] {
    for (const auto& r : p.refs) DrawRefLine(pls, p, r, w, vector);
  };
  if (!p.refs_on_top) refs();
  pls.lsty(1);
  for (size_t k = 0; k < p.series.size(); ++k) {
    DrawSeries(pls, p, p.series[k], w, SeriesColorIndex(series_before + k), vector, char_scale);
  }
  if (p.refs_on_top) refs();
}

// The legend outside the plots on the right: beside the single panel, or
// centred beside the whole column of panels (a long legend is taller than
// one panel).
void DrawLegend(plstream& pls, const std::vector<LegendEntry>& legend, const PageLayout& l,
                size_t panels, bool vector, double page_scale) {
  if (panels > 1) pls.vpor(l.left, l.right, l.bottom, l.top);
  std::vector<const char*> texts;
  std::vector<PLINT> opts, lcolors, lstyles;
  std::vector<PLFLT> lwidths;
  for (const auto& e : legend) {
    texts.push_back(e.text.c_str());
    opts.push_back(e.sample_line ? PL_LEGEND_LINE : PL_LEGEND_NONE);
    lcolors.push_back(e.color);
    lstyles.push_back(Style(e.style));
    lwidths.push_back(e.line_width);
  }
  const std::vector<PLINT> tcolors(legend.size(), kAxisColor);
  PLFLT lw = 0, lh = 0;
  pls.width(vector ? 0.5 : 1.0);
  pls.legend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, PL_POSITION_OUTSIDE | PL_POSITION_RIGHT, 0.02,
             0.0, 0.08, 0, kAxisColor, 1, 0, 0, static_cast<PLINT>(legend.size()), opts.data(), 0.8, 0.75 * page_scale, 1.8, 0.0,
             tcolors.data(), texts.data(), nullptr, nullptr, nullptr, nullptr, lcolors.data(), lstyles.data(),
             lwidths.data(), nullptr, nullptr, nullptr, nullptr);
}

// char_scale: PLplot character size factor. PLplot sizes text in millimetres
// of the device, so it is scaled with the page to keep the layout (margins,
// legend, labels) the same at any size. pllegend() sizes its text from the
// default character height, not the current one: its text scale takes
// page_scale (the page against the 1500 x 1000 px, 540 x 360 pt layout).
void Draw(plstream& pls, const Figure& f, bool vector, double char_scale, double page_scale) {
  pls.schr(0, char_scale);
  // Axis ranges first: the y labels of all panels share one distance from
  // the axes, and the plots' left edge leaves room for them.
  const std::vector<PanelRanges> ranges = ComputeRanges(f);
  const double y_label_disp = YLabelOffset_chars(f, ranges);
  PLFLT default_mm = 0, char_mm = 0, page_x0_mm = 0, page_x1_mm = 0, page_y0_mm = 0, page_y1_mm = 0;
  pls.gchr(default_mm, char_mm);
  pls.gspa(page_x0_mm, page_x1_mm, page_y0_mm, page_y1_mm);
  const PageLayout layout = LayOutPage(f, PlotLeftEdge(y_label_disp, char_mm / (page_x1_mm - page_x0_mm)));
  size_t series_before = 0;
  for (size_t i = 0; i < f.panels.size(); ++i) {
    DrawPanel(pls, f, i, layout, ranges[i], y_label_disp, series_before, vector, char_scale);
    series_before += f.panels[i].series.size();
  }
  const std::vector<LegendEntry> legend = CollectLegend(f, vector);
  if (!legend.empty()) DrawLegend(pls, legend, layout, f.panels.size(), vector, page_scale);
}

// Draws f in format fmt with PLplot onto file; returns what PLplot
// complained of (its first abort message, else its warnings), or "".
std::string DrawWithPlplot(const Figure& f, Format fmt, const PlotOptions& opt, FILE* file) {
  t_plplot_abort.clear();
  PLINT error = 0;
  char message[2048] = "";
  StderrCapture capture;
  {
    plstream pls;
    pls.sError(&error, message);
    pls.sdev(fmt == Format::kPng ? "pngcairo" : (fmt == Format::kSvg ? "svgcairo" : "pdfcairo"));
    pls.sfile(file);
    const bool vector = fmt != Format::kPng;
    const int height = static_cast<int>(std::lround(f.height_scale * (vector ? opt.vector_height : opt.png_height)));
    pls.spage(0, 0, vector ? opt.vector_width : opt.png_width, height, 0, 0);
    pls.scmap0n(256);
    pls.scolbg(255, 255, 255);
    pls.scol0(kAxisColor, 30, 30, 36);
    pls.init();
    pls.adv(0);
    // The layout was tuned at 1500 x 1000 pixels and 540 x 360 points.
    const double page_scale = vector ? std::min(opt.vector_width / 540.0, opt.vector_height / 360.0)
                                     : std::min(opt.png_width / 1500.0, opt.png_height / 1000.0);
    Draw(pls, f, vector, (vector ? 0.85 : 1.05) * page_scale, page_scale);
  }  // ~plstream ends the page, writes the file and closes it
  const std::string printed = PlplotSaid(capture.Restore());
  if (!t_plplot_abort.empty()) return OneLine(t_plplot_abort);
  if (!printed.empty()) return printed;
  if (error) return OneLine(message).empty() ? "unknown error" : OneLine(message);
  return {};
}

// cairo writes the clock's time as the PDF's /CreationDate (D:YYYYMMDDHHMMSSZ):
// overwritten in place with SOURCE_DATE_EPOCH (the reproducible-builds
// convention), or the epoch when unset, in as many bytes, so that the
// cross-reference offsets stay right and a figure is the same bytes run to run.
void StampPdfCreationDate(const fs::path& pdf, const std::string& who) {
  std::fstream f(pdf, std::ios::in | std::ios::out | std::ios::binary);
  if (!f) throw std::runtime_error(who + ": cannot reopen " + pdf.string());
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::string key = "/CreationDate (D:";
  const size_t at = text.find(key);
  if (at == std::string::npos || at + key.size() + 14 > text.size()) return;  // no date to make reproducible
  long long epoch = 0;
  if (const char* e = std::getenv("SOURCE_DATE_EPOCH"); e && *e) {
    // Digits only, up to 9999-12-31 23:59:59 UTC (the PDF date's four-digit year).
    const std::string_view text(e);
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), epoch);
    if (ec != std::errc() || end != text.data() + text.size() || text[0] == '-' || epoch > 253402300799LL) {
      throw BadInput("SOURCE_DATE_EPOCH: expected whole seconds since 1970 up to 253402300799 (9999-12-31), got \"" +
                     std::string(e) + "\"");
    }
  }
  const std::time_t t = static_cast<std::time_t>(epoch);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char date[16];
  std::strftime(date, sizeof date, "%Y%m%d%H%M%S", &utc);
  f.clear();
  f.seekp(static_cast<std::streamoff>(at + key.size()));
  f.write(date, 14);
  f.flush();
  if (!f) throw std::runtime_error(who + ": cannot write the date into " + pdf.string());
}

}  // namespace

std::vector<std::string> LegendLines(const Figure& f) {
  std::vector<std::string> lines;
  if (!f.legend || f.panels.empty()) return lines;
  for (const auto& s : f.panels[0].series) {
    if (!s.label.empty()) lines.push_back(s.label);
  }
  if (static_cast<int>(lines.size()) > kMaxLegendLines) {
    const size_t all = lines.size();
    lines.resize(kMaxLegendLines - 1);
    lines.push_back(LegendNote(all));
  }
  return lines;
}

Format ParseFormat(const std::string& s) {
  if (s == "png") return Format::kPng;
  if (s == "svg") return Format::kSvg;
  if (s == "pdf") return Format::kPdf;
  throw BadInput("unknown figure format \"" + s + "\" (use png, svg or pdf)");
}

const char* Extension(Format f) { return f == Format::kPng ? "png" : (f == Format::kSvg ? "svg" : "pdf"); }

std::vector<fs::path> PlotFigure(const Figure& f, const fs::path& dir, const std::vector<Format>& formats,
                                 const PlotOptions& opt) {
  // cairo writes the PDF's date with the local time zone's offset after it
  // ("+09'00" in Tokyo, "Z" in UTC), which changes the file's length: the
  // figures are drawn in UTC, whatever TZ says, so that they are the same
  // bytes everywhere. uavform prints no local time anywhere else.
  if (const char* tz = std::getenv("TZ"); !tz || std::string_view(tz) != "UTC0") {
    setenv("TZ", "UTC0", 1);
    tzset();
  }
  plsexit(ThrowOnPlplotExit);
  plsabort(RecordPlplotAbort);
  std::vector<fs::path> written;
  for (Format fmt : formats) {
    io::ThrowIfInterrupted();
    const fs::path path = dir / (f.name + "." + Extension(fmt));
    const std::string who = "PlotFigure(" + f.name + ")";
    io::WriteAtomically(path, who, [&](const fs::path& tmp) {
      PlotOutput out(tmp, who, path);
      const std::string complaint = DrawWithPlplot(f, fmt, opt, out.file());
      out.Finish();  // a full disk first: it is the cause of anything else
      if (!complaint.empty()) throw std::runtime_error(who + ": PLplot could not draw " + path.string() + ": " + complaint);
      if (fmt == Format::kPdf) StampPdfCreationDate(tmp, who);
      std::error_code ec;
      if (!fs::exists(tmp, ec) || fs::file_size(tmp, ec) == 0) {
        throw std::runtime_error(who + ": PLplot wrote nothing to " + path.string());
      }
    });
    written.push_back(path);
  }
  return written;
}

}  // namespace uavform::figures
