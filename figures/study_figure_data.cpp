#include "figures/study_figure_data.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "io/read_file.hpp"
#include "stats/statistics.hpp"

namespace uavform::figures {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const Eigen::Vector3f kBlue{0.122f, 0.467f, 0.706f}, kOrange{1.0f, 0.498f, 0.055f}, kDark{0.2f, 0.2f, 0.25f},
    kRed{0.75f, 0.2f, 0.2f};

// Tableau 10, for one series per grid point.
const Eigen::Vector3f kTableau[10] = {{0.122f, 0.467f, 0.706f}, {1.0f, 0.498f, 0.055f}, {0.173f, 0.627f, 0.173f},
                                      {0.839f, 0.153f, 0.157f}, {0.580f, 0.404f, 0.741f}, {0.549f, 0.337f, 0.294f},
                                      {0.890f, 0.467f, 0.761f}, {0.498f, 0.498f, 0.498f}, {0.737f, 0.741f, 0.133f},
                                      {0.090f, 0.745f, 0.812f}};

std::string G(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
std::string F(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The study key a results column comes from: "uav[s1].position_m[0]" ->
// "uav.position_m", "autopilot.kp[0]" -> "autopilot.kp".
std::string KeyOfColumn(std::string c) {
  if (c.rfind("uav[", 0) == 0) {
    const size_t close = c.find("].");
    if (close != std::string::npos) c = "uav." + c.substr(close + 2);
  }
  if (c.size() > 3 && c.back() == ']' && c[c.size() - 3] == '[') c.resize(c.size() - 3);
  return c;
}

std::optional<double> MedianOf(std::vector<double> v, double p = 0.5) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  return stats::Quantile(v, p);
}

bool Ran(const study::VariantRow& r) { return r.status != "invalid"; }

}  // namespace

std::string ColumnStem(const std::string& column) {
  std::string o;
  for (char c : column) {
    if (c == '[') {
      o += '_';
    } else if (c == ']') {
      continue;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-') {
      o += c;
    } else {
      o += '_';
    }
  }
  return o;
}

StudyFolderData LoadStudyFolderData(const fs::path& dir) {
  StudyFolderData s;
  s.dir = dir;
  const fs::path sj = dir / "study.json";
  std::error_code ec;
  if (!fs::is_regular_file(sj, ec)) {
    throw std::runtime_error(dir.string() + ": no study.json (the study is not merged yet: `uavform study merge " + dir.string() + "`)");
  }
  s.study_json = io::ReadWholeFile(sj);
  json j;
  try {
    j = json::parse(s.study_json);
    const json& st = j.at("study");
    s.name = st.at("name").get<std::string>();
    s.description = st.value("description", "");
    s.source = st.value("source", "");
    s.base = st.value("base", "");
    s.base_source = st.value("base_source", "");
    s.samples = st.at("samples").get<long>();
    s.seed = st.at("seed").get<std::uint64_t>();
    s.variants = st.at("variants").get<long>();
    s.wing_span_m = j.at("aggregates").at("wing_span_m").get<double>();
    s.kept = j.value("kept", std::vector<long>{});
    s.common_draws = st.value("common_draws", false);
    std::set<std::string> grid_keys, log_keys;
    for (const json& g : st.at("grid")) {
      StudyGridAxis a;
      a.key = g.at("key").at("key").get<std::string>();
      a.axis_label = a.key;
      grid_keys.insert(a.key);
      const auto values = g.at("values").get<std::vector<std::vector<double>>>();
      std::vector<int> varying;
      if (!values.empty() && values[0].size() == 3) {
        for (int c = 0; c < 3; ++c) {
          for (const auto& v : values) {
            if (v[c] != values[0][c]) {
              varying.push_back(c);
              break;
            }
          }
        }
      }
      bool uniform = true;  // every value sets its three components alike
      for (const auto& v : values) uniform = uniform && v.size() == 3 && v[0] == v[1] && v[1] == v[2];
      if (varying.size() == 1) a.axis_label = a.key + "[" + std::to_string(varying[0]) + "]";
      // A string or boolean key: its values by name, its column their places.
      const std::vector<std::string> names = g.value("labels", std::vector<std::string>{});
      for (const auto& name : names) a.labels.push_back(name);
      for (const auto& v : names.empty() ? values : std::vector<std::vector<double>>{}) {
        if (v.size() == 1 || uniform) {
          a.labels.push_back(G(v[0]));
        } else if (varying.size() == 1) {
          a.labels.push_back(G(v[varying[0]]));
        } else {
          a.labels.push_back("[" + G(v[0]) + ", " + G(v[1]) + ", " + G(v[2]) + "]");
        }
      }
      s.grid.push_back(a);
    }
    for (const json& r : st.at("random")) {
      if (r.at("distribution").get<std::string>() == "log_uniform") log_keys.insert(r.at("key").at("key").get<std::string>());
    }
    s.table = study::ReadResults(dir / "results.csv");
    for (size_t c = 0; c < s.table.varied_columns.size(); ++c) {
      StudyColumn col;
      col.name = s.table.varied_columns[c];
      col.key = KeyOfColumn(col.name);
      col.grid = grid_keys.count(col.key) > 0;
      if (col.grid) {
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (const auto& row : s.table.rows) lo = std::min(lo, row.varied[c]), hi = std::max(hi, row.varied[c]);
        col.log_scale = lo > 0 && hi >= 10 * lo;
      } else {
        col.log_scale = log_keys.count(col.key) > 0;
      }
      s.columns.push_back(col);
    }
  } catch (const json::exception& e) {
    throw std::runtime_error(sj.string() + ": not a study summary: " + e.what());
  }
  return s;
}

std::vector<size_t> GridValueIndices(const StudyFolderData& s, long index) {
  std::vector<size_t> idx(s.grid.size());
  long g = index / std::max(1L, s.samples);
  for (size_t k = s.grid.size(); k-- > 0;) {
    const long n = std::max<long>(1, static_cast<long>(s.grid[k].labels.size()));
    idx[k] = static_cast<size_t>(g % n);
    g /= n;
  }
  return idx;
}

std::string GridPointLabel(const StudyFolderData& s, size_t g) {
  const std::vector<size_t> idx = GridValueIndices(s, static_cast<long>(g) * std::max(1L, s.samples));
  std::string o;
  for (size_t k = 0; k < s.grid.size(); ++k) {
    const std::string& key = s.grid[k].axis_label;  // its last part: "game.c" -> "c"
    o += (k ? ", " : "") + key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1) + " = " + s.grid[k].labels[idx[k]];
  }
  return o;
}

Series EcdfSeries(const study::ResultsTable& t) {
  Series e;
  e.label = "t_converged";
  e.color = kBlue;
  e.steps = true;
  long ran = 0;
  std::vector<double> tc;
  for (const auto& r : t.rows) {
    if (!Ran(r)) continue;
    ++ran;
    if (r.converged && r.t_converged_s) tc.push_back(*r.t_converged_s);
  }
  if (tc.empty()) return e;
  std::sort(tc.begin(), tc.end());
  e.x.push_back(tc.front());
  e.y.push_back(0.0);
  for (size_t k = 0; k < tc.size(); ++k) {
    if (k + 1 < tc.size() && tc[k + 1] == tc[k]) continue;  // the last of equal values
    e.x.push_back(tc[k]);
    e.y.push_back(100.0 * static_cast<double>(k + 1) / static_cast<double>(ran));
  }
  return e;
}

Histogram MakeHistogram(const std::vector<double>& values) {
  Histogram h;
  if (values.empty()) return h;
  const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
  const double lo = *mn, hi = *mx;
  const int target = std::clamp(static_cast<int>(std::ceil(std::sqrt(static_cast<double>(values.size())))), 5, 30);
  // The smallest width m * 10^e (m = 1, 2, 5) giving at most `target` bins;
  // edges are whole multiples of it, computed as (k * m) / 10^-e or
  // (k * m) * 10^e so that they are the doubles nearest the decimal edges.
  const double raw = hi > lo ? (hi - lo) / target : 0.1 * std::max(1.0, std::abs(lo));
  // Edges are whole multiples k of the width, computed as (k m) / 10^-e or
  // (k m) 10^e so that they are the doubles nearest the decimal edges.
  auto edge = [](long k, int m, int e) {
    return e >= 0 ? static_cast<double>(k * m) * std::pow(10.0, e) : static_cast<double>(k * m) / std::pow(10.0, -e);
  };
  // The bin holding v: k with edge(k) <= v < edge(k + 1).
  auto bin_of = [&](double v, int m, int e) {
    long k = static_cast<long>(std::floor(v / edge(1, m, e)));
    while (edge(k, m, e) > v) --k;
    while (edge(k + 1, m, e) <= v) ++k;
    return k;
  };
  // The width m * 10^e (m = 1, 2, 5; e from one below raw's decade to one
  // above) whose bin count is closest to target, the narrower on a tie.
  const int e0 = static_cast<int>(std::floor(std::log10(raw)));
  int e = e0, m = 1;
  long best = -1;
  for (int ee = e0 - 1; ee <= e0 + 1; ++ee) {
    for (int mm : {1, 2, 5}) {
      const long n = bin_of(hi, mm, ee) - bin_of(lo, mm, ee) + 1;
      if (best < 0 || std::abs(n - target) < std::abs(best - target)) best = n, e = ee, m = mm;
    }
  }
  const long first = bin_of(lo, m, e), last = bin_of(hi, m, e);
  for (long k = first; k <= last + 1; ++k) h.edges.push_back(edge(k, m, e));
  h.counts.assign(h.edges.size() - 1, 0);
  for (double v : values) {
    const size_t b = static_cast<size_t>(std::upper_bound(h.edges.begin(), h.edges.end(), v) - h.edges.begin()) - 1;
    ++h.counts[b];
  }
  return h;
}

bool PerValue(const study::ResultsTable& t, size_t c, bool grid) {
  if (grid) return true;
  std::set<double> distinct;
  for (const auto& r : t.rows) {
    if (!Ran(r)) continue;
    distinct.insert(r.varied[c]);
    if (static_cast<int>(distinct.size()) > kMaxPerValue) return false;
  }
  return true;
}

std::vector<KeyBin> BinByColumn(const study::ResultsTable& t, size_t c, bool per_value) {
  std::vector<const study::VariantRow*> ran;
  for (const auto& r : t.rows) {
    if (Ran(r)) ran.push_back(&r);
  }
  std::stable_sort(ran.begin(), ran.end(), [&](auto* a, auto* b) { return a->varied[c] < b->varied[c]; });
  // Runs [begin, end) of ran, one per point.
  std::vector<std::pair<size_t, size_t>> runs;
  const size_t n = ran.size();
  if (per_value) {
    for (size_t i = 0; i < n;) {
      size_t j = i + 1;
      while (j < n && ran[j]->varied[c] == ran[i]->varied[c]) ++j;
      runs.push_back({i, j});
      i = j;
    }
  } else {
    const size_t bins = static_cast<size_t>(std::clamp<long>(static_cast<long>(n) / kMinPerBin, 1, kMaxBins));
    size_t begin = 0;
    for (size_t b = 1; b <= bins; ++b) {
      size_t end = b == bins ? n : (b * n) / bins;
      while (end < n && end > 0 && ran[end]->varied[c] == ran[end - 1]->varied[c]) ++end;
      if (end > begin) runs.push_back({begin, end});
      begin = std::max(begin, end);
    }
  }
  std::vector<KeyBin> out;
  for (const auto& [b, e] : runs) {
    KeyBin k;
    std::vector<double> xs, tc;
    for (size_t i = b; i < e; ++i) {
      xs.push_back(ran[i]->varied[c]);
      ++k.ran;
      if (ran[i]->converged && ran[i]->t_converged_s) {
        ++k.converged;
        tc.push_back(*ran[i]->t_converged_s);
      }
    }
    k.lo = xs.front();
    k.hi = xs.back();
    k.x = per_value ? xs.front() : *MedianOf(xs);
    k.share = static_cast<double>(k.converged) / static_cast<double>(k.ran);
    const stats::Interval w = stats::WilsonInterval(k.converged, k.ran);
    k.share_lo = w.lo;
    k.share_hi = w.hi;
    k.t_median_s = MedianOf(tc);
    k.t_q25_s = MedianOf(tc, 0.25);
    k.t_q75_s = MedianOf(tc, 0.75);
    out.push_back(k);
  }
  return out;
}

std::vector<HeatCell> HeatCells(const StudyFolderData& s, size_t a, size_t b) {
  const size_t na = s.grid[a].labels.size(), nb = s.grid[b].labels.size();
  std::vector<HeatCell> cells(na * nb);
  std::vector<std::vector<double>> tc(cells.size()), sat(cells.size());
  for (const auto& r : s.table.rows) {
    if (!Ran(r)) continue;
    const std::vector<size_t> idx = GridValueIndices(s, r.index);
    const size_t c = idx[b] * na + idx[a];
    HeatCell& h = cells[c];
    ++h.ran;
    if (r.converged && r.t_converged_s) {
      ++h.converged;
      tc[c].push_back(*r.t_converged_s);
    }
    if (r.input_saturation_fraction) sat[c].push_back(*r.input_saturation_fraction);
    if (r.min_separation_m) {
      h.min_separation_m = std::min(h.min_separation_m.value_or(*r.min_separation_m), *r.min_separation_m);
      if (*r.min_separation_m < s.wing_span_m) ++h.below_wing_span;
    }
  }
  for (size_t c = 0; c < cells.size(); ++c) {
    cells[c].t_median_s = MedianOf(tc[c]);
    cells[c].saturation_median = MedianOf(sat[c]);
  }
  return cells;
}

namespace {

// A histogram of values (MakeHistogram's bins) as a series.
Series HistogramSeries(const std::vector<double>& values, const std::string& label, const Eigen::Vector3f& color) {
  const Histogram hist = MakeHistogram(values);
  Series hs;
  hs.label = label;
  hs.color = color;
  hs.histogram = true;
  hs.x = hist.edges;
  hs.y.assign(hist.counts.begin(), hist.counts.end());
  return hs;
}

}  // namespace

std::vector<Figure> BuildStudyFigures(const StudyFolderData& s) {
  std::vector<Figure> figs;
  const study::ResultsTable& t = s.table;
  long ran = 0, converged = 0, below = 0;
  std::vector<double> tc, sep;
  for (const auto& r : t.rows) {
    if (!Ran(r)) continue;
    ++ran;
    if (r.converged && r.t_converged_s) ++converged, tc.push_back(*r.t_converged_s);
    if (r.min_separation_m) {
      sep.push_back(*r.min_separation_m);
      below += *r.min_separation_m < s.wing_span_m;
    }
  }
  const std::string of = std::to_string(ran) + " variants that ran";
  const double share = ran ? 100.0 * converged / ran : 0.0;

  if (!tc.empty()) {
    Figure f{"t_converged_ecdf", "Time to converge: empirical CDF over the " + of, "t_converged (s)", {}};
    Panel p;
    p.y_label = "converged by then (%)";
    p.series.push_back(EcdfSeries(t));
    p.refs.push_back({false, share, "converged in all: " + F("%.1f", share) + " %", {0.3f, 0.3f, 0.3f}, LineStyle::kDashed, true});
    p.y_fixed = std::make_pair(0.0, 105.0);
    f.panels.push_back(p);
    f.legend = false;
    figs.push_back(f);

    Figure h{"t_converged_hist", "Time to converge (" + std::to_string(converged) + " of " + std::to_string(ran) + " converged)", "t_converged (s)", {}};
    Panel hp;
    hp.y_label = "variants";
    hp.series.push_back(HistogramSeries(tc, "t_converged", kBlue));
    h.panels.push_back(hp);
    h.legend = false;
    figs.push_back(h);
  }
  if (!sep.empty()) {
    Figure f{"min_separation_hist",
             "Closest approach per variant (" + std::to_string(below) + " of " + std::to_string(sep.size()) +
                 " below the wing span)",
             "minimum separation (m)", {}};
    Panel p;
    p.y_label = "variants";
    p.series.push_back(HistogramSeries(sep, "min separation", kDark));
    p.refs.push_back({true, s.wing_span_m, "wing span " + F("%.2f", s.wing_span_m) + " m", kRed, LineStyle::kDashed});
    f.panels.push_back(p);
    f.legend = false;
    figs.push_back(f);
  }
  if (!tc.empty()) {
    Figure f{"min_separation_vs_t_converged",
             "Closest approach against time to converge (" + std::to_string(converged) + " converged)",
             "t_converged (s)", {}};
    Panel p;
    p.y_label = "minimum separation (m)";
    Series sc;
    sc.label = "variant";
    sc.color = kBlue;
    sc.markers_only = true;
    for (const auto& r : t.rows) {
      if (!Ran(r) || !r.converged || !r.t_converged_s || !r.min_separation_m) continue;
      sc.x.push_back(*r.t_converged_s);
      sc.y.push_back(*r.min_separation_m);
    }
    p.series.push_back(sc);
    p.refs.push_back({false, s.wing_span_m, "wing span " + F("%.2f", s.wing_span_m) + " m", kRed, LineStyle::kDashed});
    f.panels.push_back(p);
    f.legend = false;
    figs.push_back(f);
  }

  // Heat maps over each pair of grid keys.
  for (size_t a = 0; a < s.grid.size(); ++a) {
    for (size_t b = a + 1; b < s.grid.size(); ++b) {
      if (s.grid[a].labels.size() < 2 || s.grid[b].labels.size() < 2) continue;
      const std::vector<HeatCell> cells = HeatCells(s, a, b);
      const std::string pair = ColumnStem(s.grid[a].axis_label) + "_x_" + ColumnStem(s.grid[b].axis_label);
      const std::string over = s.grid.size() > 2 ? " (over the other grid keys)" : "";
      auto heat = [&](const std::string& stem, const std::string& title, const std::string& bar_label, auto value, auto text) {
        Figure f{stem + "_" + pair, title + over, s.grid[a].axis_label, {}};
        Panel p;
        p.y_label = s.grid[b].axis_label;
        HeatMap h;
        h.x_ticks = s.grid[a].labels;
        h.y_ticks = s.grid[b].labels;
        h.value_label = bar_label;
        for (const HeatCell& cell : cells) {
          const std::optional<double> v = value(cell);
          h.values.push_back(v ? *v : std::numeric_limits<double>::quiet_NaN());
          h.cell_text.push_back(text(cell));
        }
        p.heat_map = h;
        f.panels.push_back(p);
        f.legend = false;
        figs.push_back(f);
      };
      heat("heat_t_converged", "Median time to converge", "median t_converged (s)",
           [](const HeatCell& c) { return c.t_median_s; },
           [](const HeatCell& c) {
             const std::string n = std::to_string(c.converged) + "/" + std::to_string(c.ran) + " conv.";
             return (c.t_median_s ? F("%.1f s", *c.t_median_s) : std::string("none")) + "\n" + n;
           });
      heat("heat_saturation", "Median share of saturated input samples", "median input saturation (%)",
           [](const HeatCell& c) { return c.saturation_median ? std::optional<double>(100 * *c.saturation_median) : std::nullopt; },
           [](const HeatCell& c) { return c.saturation_median ? F("%.1f %%", 100 * *c.saturation_median) : std::string("-"); });
      heat("heat_min_separation", "Smallest separation", "smallest separation (m)",
           [](const HeatCell& c) { return c.min_separation_m; },
           [](const HeatCell& c) {
             return (c.min_separation_m ? F("%.2f m", *c.min_separation_m) : std::string("-")) + "\n" +
                    std::to_string(c.below_wing_span) + "/" + std::to_string(c.ran) + " below span";
           });
    }
  }
  // Share converged and median t_converged against each varied column:
  // grid keys, then the other keys, then per-UAV keys. A column not of the
  // grid gets one series per grid point when there are 2 to kMaxGridSeries.
  size_t grid_points = 1;
  for (const auto& g : s.grid) grid_points *= g.labels.size();
  const bool per_point = !s.grid.empty() && grid_points >= 2 && grid_points <= static_cast<size_t>(kMaxGridSeries);
  std::vector<size_t> order;
  for (int pass = 0; pass < 3; ++pass) {
    for (size_t c = 0; c < s.columns.size(); ++c) {
      const bool uav = s.columns[c].key.rfind("uav.", 0) == 0;
      if ((pass == 0 && s.columns[c].grid) || (pass == 1 && !s.columns[c].grid && !uav) || (pass == 2 && !s.columns[c].grid && uav)) {
        order.push_back(c);
      }
    }
  }
  for (size_t c : order) {
    const StudyColumn& col = s.columns[c];
    // A component set together with an earlier one of its key (a scalar
    // range or grid value on a 3-vector) would repeat that one's figure.
    bool repeats = false;
    for (size_t e = 0; e < c && !repeats; ++e) {
      if (s.columns[e].key != col.key) continue;
      repeats = std::all_of(t.rows.begin(), t.rows.end(), [&](const study::VariantRow& r) { return r.varied[e] == r.varied[c]; });
    }
    if (repeats) continue;
    const bool per_value = PerValue(t, c, col.grid);
    // The tables the series are drawn from: the whole study, or each grid point.
    std::vector<std::pair<std::string, study::ResultsTable>> parts;
    if (per_point && !col.grid) {
      for (size_t g = 0; g < grid_points; ++g) {
        study::ResultsTable part;
        part.varied_columns = t.varied_columns;
        for (const auto& r : t.rows) {
          if (static_cast<size_t>(r.index / std::max(1L, s.samples)) == g) part.rows.push_back(r);
        }
        parts.push_back({GridPointLabel(s, g), std::move(part)});
      }
    } else {
      parts.push_back({"", t});
    }
    Panel sp, tp;
    sp.y_label = "converged (%)";
    sp.log_x = tp.log_x = col.log_scale;
    sp.y_fixed = std::make_pair(-3.0, 105.0);
    tp.y_label = "median t_conv. (s)";
    std::vector<std::vector<KeyBin>> binned;
    size_t most_bins = 0;
    for (const auto& part : parts) {
      binned.push_back(BinByColumn(part.second, c, per_value));
      if (binned.back().size() > most_bins) most_bins = binned.back().size();
    }
    for (size_t k = 0; k < parts.size(); ++k) {
      const std::vector<KeyBin>& bins = binned[k];
      const Eigen::Vector3f color = parts.size() == 1 ? kBlue : kTableau[k % 10];
      Series share_s, med;
      share_s.label = med.label = parts[k].first;
      share_s.color = color;
      med.color = parts.size() == 1 ? kOrange : color;
      share_s.markers = med.markers = true;
      for (const auto& b : bins) {
        share_s.x.push_back(b.x);
        share_s.y.push_back(100 * b.share);
        share_s.y_lo.push_back(100 * b.share_lo);
        share_s.y_hi.push_back(100 * b.share_hi);
        if (!b.t_median_s) continue;
        med.x.push_back(b.x);
        med.y.push_back(*b.t_median_s);
        med.y_lo.push_back(*b.t_q25_s);
        med.y_hi.push_back(*b.t_q75_s);
      }
      sp.series.push_back(share_s);
      tp.series.push_back(med);
    }
    if (most_bins < 2) continue;
    const std::string how = per_value ? "per value" : (parts.size() > 1 ? "binned per grid point" : std::to_string(most_bins) + " equal-count bins");
    Figure f{"by_" + ColumnStem(col.name), "Against " + col.name + " (" + how + ")", col.name, {sp, tp}};
    f.legend = parts.size() > 1;
    figs.push_back(f);
  }
  return figs;
}

}  // namespace uavform::figures
