#include "figures/figure_plot.hpp"

#include "io/atomic_write.hpp"

#include <plplot/plstream.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace uavform::figures {
namespace {

namespace fs = std::filesystem;

constexpr int kAxisColor = 1;    // cmap0 index for axes and text
constexpr int kFirstSeries = 16;  // cmap0 indices from here on are set per figure
constexpr int kMaxLegend = 14;

// PLplot reports fatal errors through plexit(); make them exceptions.
int ThrowOnPlplotExit(PLCHAR_VECTOR message) { throw std::runtime_error(std::string("PLplot: ") + message); }

int Style(LineStyle s) { return s == LineStyle::kSolid ? 1 : (s == LineStyle::kDashed ? 3 : 2); }

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void Pad(double frac) {
    if (!(hi >= lo)) lo = 0, hi = 1;
    if (hi - lo < 1e-12) {
      const double d = std::max(1e-3, std::abs(hi) * 0.1);
      lo -= d;
      hi += d;
    }
    const double p = (hi - lo) * frac;
    lo -= p;
    hi += p;
  }
};

double Y(const Panel& p, double v) { return p.log_y ? std::log10(std::max(v, 1e-12)) : v; }

void Draw(plstream& pls, const Figure& f, bool vector) {
  const size_t np = f.panels.size();
  pls.schr(0, vector ? 0.85 : 1.05);
  // The page: left margin for labels, right margin for the legend.
  const double left = 0.11, right = f.legend ? 0.72 : 0.95, top = 0.91, bottom = 0.09, gap = 0.025;
  const double h = (top - bottom - gap * (np - 1)) / np;
  int color = kFirstSeries;
  for (size_t i = 0; i < np; ++i) {
    const Panel& p = f.panels[i];
    Range xr, yr;
    for (const auto& s : p.series) {
      for (double x : s.x) xr.Add(x);
      for (double y : s.y) {
        if (!p.log_y || y > 0) yr.Add(Y(p, y));
      }
    }
    for (const auto& r : p.refs) {
      if (!r.vertical && (!p.log_y || r.value > 0)) yr.Add(Y(p, r.value));
    }
    if (p.y_range) {
      yr.lo = std::max(yr.lo, Y(p, p.y_range->first));
      yr.hi = std::min(yr.hi, Y(p, p.y_range->second));
    }
    xr.Pad(p.equal_aspect ? 0.03 : 0.0);
    yr.Pad(0.05);
    const double y1 = top - i * (h + gap), y0 = y1 - h;
    if (p.equal_aspect) {
      pls.vpas(left, right, y0, y1, (yr.hi - yr.lo) / (xr.hi - xr.lo));
    } else {
      pls.vpor(left, right, y0, y1);
    }
    pls.wind(xr.lo, xr.hi, yr.lo, yr.hi);
    pls.col0(kAxisColor);
    pls.width(vector ? 0.6 : 1.0);
    const bool last = i + 1 == np;
    pls.box(last ? "bcnst" : "bcst", 0.0, 0, p.log_y ? "bcnstvl" : "bcnstv", 0.0, 0);
    pls.mtex("l", 4.2, 0.5, 0.5, p.y_label.c_str());
    if (last) pls.mtex("b", 2.8, 0.5, 0.5, (p.x_label.empty() ? f.x_label : p.x_label).c_str());
    if (i == 0) pls.mtex("t", 1.2, 0.5, 0.5, f.title.c_str());
    // Reference lines.
    for (const auto& r : p.refs) {
      pls.scol0a(15, static_cast<int>(255 * r.color.x()), static_cast<int>(255 * r.color.y()),
                 static_cast<int>(255 * r.color.z()), 1.0);
      pls.col0(15);
      pls.lsty(Style(r.style));
      pls.width(vector ? 0.8 : 1.5);
      if (r.vertical) {
        pls.join(r.value, yr.lo, r.value, yr.hi);
        if (!r.label.empty()) pls.ptex(r.value + 0.008 * (xr.hi - xr.lo), yr.hi - 0.07 * (yr.hi - yr.lo), 1, 0, 0.0, r.label.c_str());
      } else if (!p.log_y || r.value > 0) {
        const double y = Y(p, r.value);
        if (y < yr.lo || y > yr.hi) continue;
        pls.join(xr.lo, y, xr.hi, y);
        // Label above the line in the lower half of the panel, below it in the upper half.
        const double dy = (y > 0.5 * (yr.lo + yr.hi) ? -0.09 : 0.03) * (yr.hi - yr.lo);
        if (!r.label.empty()) pls.ptex(xr.hi - 0.01 * (xr.hi - xr.lo), y + dy, 1, 0, 1.0, r.label.c_str());
      }
    }
    pls.lsty(1);
    // Series, clipped to the window by PLplot.
    std::vector<std::string> texts;
    std::vector<PLINT> opts, lcolors, lstyles, tcolors;
    std::vector<PLFLT> lwidths;
    for (const auto& s : p.series) {
      if (color >= 255) color = kFirstSeries;
      pls.scol0a(color, static_cast<int>(255 * s.color.x()), static_cast<int>(255 * s.color.y()),
                 static_cast<int>(255 * s.color.z()), 1.0);
      pls.col0(color);
      std::vector<PLFLT> ys(s.y.size());
      std::transform(s.y.begin(), s.y.end(), ys.begin(), [&](double v) { return Y(p, v); });
      if (s.markers_only) {
        pls.schr(0, vector ? 0.85 : 1.05);
        pls.poin(static_cast<PLINT>(s.x.size()), s.x.data(), ys.data(), 17);
      } else {
        pls.lsty(Style(s.style));
        pls.width(vector ? 1.0 : 2.0);
        pls.line(static_cast<PLINT>(s.x.size()), s.x.data(), ys.data());
        pls.lsty(1);
      }
      if (!s.label.empty() && static_cast<int>(texts.size()) < kMaxLegend) {
        texts.push_back(s.label);
        opts.push_back(PL_LEGEND_LINE);
        lcolors.push_back(color);
        lstyles.push_back(Style(s.style));
        lwidths.push_back(vector ? 1.0 : 2.0);
        tcolors.push_back(kAxisColor);
      }
      ++color;
    }
    if (f.legend && !texts.empty() && (i == 0 || f.panels.size() == 1)) {
      std::vector<const char*> tp;
      for (const auto& t : texts) tp.push_back(t.c_str());
      PLFLT lw = 0, lh = 0;
      pls.width(vector ? 0.5 : 1.0);
      pls.legend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, PL_POSITION_OUTSIDE | PL_POSITION_RIGHT,
                 0.02, 0.0, 0.08, 0, kAxisColor, 1, 0, 0, static_cast<PLINT>(texts.size()), opts.data(), 0.8, 0.75, 1.8, 0.0,
                 tcolors.data(), tp.data(), nullptr, nullptr, nullptr, nullptr, lcolors.data(), lstyles.data(),
                 lwidths.data(), nullptr, nullptr, nullptr, nullptr);
    }
  }
}

}  // namespace

Format ParseFormat(const std::string& s) {
  if (s == "png") return Format::kPng;
  if (s == "svg") return Format::kSvg;
  if (s == "pdf") return Format::kPdf;
  throw std::invalid_argument("unknown figure format \"" + s + "\" (use png, svg or pdf)");
}

const char* Extension(Format f) { return f == Format::kPng ? "png" : (f == Format::kSvg ? "svg" : "pdf"); }

std::vector<fs::path> PlotFigure(const Figure& f, const fs::path& dir, const std::vector<Format>& formats,
                                 const PlotOptions& opt) {
  plsexit(ThrowOnPlplotExit);
  std::vector<fs::path> written;
  for (Format fmt : formats) {
    const fs::path path = dir / (f.name + "." + Extension(fmt));
    io::WriteAtomically(path, "PlotFigure(" + f.name + ")", [&](const fs::path& tmp) {
      {
        plstream pls;
        pls.sdev(fmt == Format::kPng ? "pngcairo" : (fmt == Format::kSvg ? "svgcairo" : "pdfcairo"));
        pls.sfnam(tmp.c_str());
        const bool vector = fmt != Format::kPng;
        pls.spage(0, 0, vector ? opt.vector_width : opt.png_width, vector ? opt.vector_height : opt.png_height, 0, 0);
        pls.scmap0n(256);
        pls.scolbg(255, 255, 255);
        pls.scol0(kAxisColor, 30, 30, 36);
        pls.init();
        pls.adv(0);
        Draw(pls, f, vector);
      }  // ~plstream ends the page and closes the file
      std::error_code ec;
      if (!fs::exists(tmp, ec) || fs::file_size(tmp, ec) == 0) {
        throw std::runtime_error("PlotFigure(): PLplot wrote nothing to " + tmp.string());
      }
    });
    written.push_back(path);
  }
  return written;
}

}  // namespace uavform::figures
