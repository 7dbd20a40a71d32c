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
#include "run/line_reader.hpp"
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

bool Ran(const StudyRow& r) { return r.status != "invalid"; }

// The type-7 p-quantile of the times of `ran` variants of which those in t
// converged, the others counting as never (+infinity): none when it is never.
std::optional<double> QuantileCountingNever(std::vector<double> t, long ran, double p = 0.5) {
  if (ran <= 0) return std::nullopt;
  std::sort(t.begin(), t.end());
  const double h = p * static_cast<double>(ran - 1);
  const size_t lo = static_cast<size_t>(std::floor(h)), hi = static_cast<size_t>(std::ceil(h));
  if (hi >= t.size()) return std::nullopt;
  return t[lo] + (h - static_cast<double>(lo)) * (t[hi] - t[lo]);
}

// The study's settings from study.json (j, and st its "study").
void ReadStudySummary(const json& j, const json& st, StudyFolderData& s) {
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
}

// The components (0, 1, 2) in which a grid key's 3-vector values differ
// from its first value; none for scalar values.
std::vector<int> VaryingComponents(const std::vector<std::vector<double>>& values) {
  std::vector<int> varying;
  if (values.empty() || values[0].size() != 3) return varying;
  for (int c = 0; c < 3; ++c) {
    for (const auto& v : values) {
      if (v[c] != values[0][c]) {
        varying.push_back(c);
        break;
      }
    }
  }
  return varying;
}

// One entry of study.json's "grid": the key, its axis label and one label
// per value (StudyGridAxis).
StudyGridAxis ReadGridAxis(const json& g) {
  StudyGridAxis a;
  a.key = g.at("key").at("key").get<std::string>();
  a.axis_label = a.key;
  const auto values = g.at("values").get<std::vector<std::vector<double>>>();
  const std::vector<int> varying = VaryingComponents(values);
  bool uniform = true;  // every value sets its three components alike
  for (const auto& v : values) uniform = uniform && v.size() == 3 && v[0] == v[1] && v[1] == v[2];
  if (varying.size() == 1) a.axis_label = a.key + "[" + std::to_string(varying[0]) + "]";
  // A string or boolean key: its values by name, its column their places.
  const std::vector<std::string> names = g.value("labels", std::vector<std::string>{});
  a.categorical = !names.empty();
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
  return a;
}

// The keys that study.json's "random" (st) draws log-uniformly.
std::set<std::string> LogUniformKeys(const json& st) {
  std::set<std::string> keys;
  for (const json& r : st.at("random")) {
    if (r.at("distribution").get<std::string>() == "log_uniform") {
      keys.insert(r.at("key").at("key").get<std::string>());
    }
  }
  return keys;
}

// How each varied column of t was varied: a grid key's column takes a log
// axis when its values are positive and a factor >= 10 apart, another
// column when its key is drawn log-uniformly.
std::vector<StudyColumn> DescribeColumns(const StudyRows& t,
                                         const std::set<std::string>& grid_keys,
                                         const std::set<std::string>& log_keys) {
  std::vector<StudyColumn> columns;
  for (size_t c = 0; c < t.varied_columns.size(); ++c) {
    StudyColumn col;
    col.name = t.varied_columns[c];
    col.key = KeyOfColumn(col.name);
    col.grid = grid_keys.count(col.key) > 0;
    if (col.grid) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const auto& row : t.rows) {
        lo = std::min(lo, row.varied[c]), hi = std::max(hi, row.varied[c]);
      }
      col.log_scale = lo > 0 && hi >= 10 * lo;
    } else {
      col.log_scale = log_keys.count(col.key) > 0;
    }
    columns.push_back(col);
  }
  return columns;
}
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

namespace {

// The four statuses as static text (StudyRow::status views one of them).
std::string_view StaticStatus(const std::string& status) {
  for (std::string_view s : {"completed", "envelope_exit", "integrator_failure", "invalid"}) {
    if (status == s) return s;
  }
  throw std::logic_error("StudyRows: status \"" + status + "\" (ReadResults checks it)");
}

}  // namespace

void StudyRows::Add(const study::VariantRow& r) {
  StudyRow row;
  row.index = r.index;
  row.status = StaticStatus(r.status);
  row.converged = r.converged;
  row.t_converged_s = r.t_converged_s;
  row.w_final_max_m2 = r.w_final_max_m2;
  row.min_separation_m = r.min_separation_m;
  row.input_saturation_fraction = r.input_saturation_fraction;
  row.start_separation_m = r.start_separation_m;
  row.message = r.message;
  rows.push_back(std::move(row));
  if (varied_.capacity() == 0) varied_.reserve(rows.capacity() * r.varied.size());
  varied_.insert(varied_.end(), r.varied.begin(), r.varied.end());
}

void StudyRows::Finish() {
  for (size_t k = 0; k < rows.size(); ++k) rows[k].varied = varied_.data() + k * varied_columns.size();
}

StudyRows StudyRows::Read(const fs::path& csv) {
  StudyRows out;
  // The rows counted first: a growing vector would hold up to twice them.
  if (const size_t lines = run::CountLines(csv); lines > 1) out.rows.reserve(lines - 1);
  out.varied_columns = study::ForEachResult(csv, false, [&out](study::VariantRow& r) { out.Add(r); });
  out.Finish();
  return out;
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
  try {
    const json j = json::parse(s.study_json);
    const json& st = j.at("study");
    ReadStudySummary(j, st, s);
    std::set<std::string> grid_keys;
    for (const json& g : st.at("grid")) {
      s.grid.push_back(ReadGridAxis(g));
      grid_keys.insert(s.grid.back().key);
    }
    const std::set<std::string> log_keys = LogUniformKeys(st);
    s.table = StudyRows::Read(dir / "results.csv");
    s.columns = DescribeColumns(s.table, grid_keys, log_keys);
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

Series EcdfSeries(const StudyRows& t) {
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
  // More than kMaxScatterPoints steps: a step is drawn only where x has moved
  // a kMaxScatterPoints-th of the range since the last one drawn (and the
  // last), so the staircase is off by under that in x.
  const double min_step = tc.size() > static_cast<size_t>(kMaxScatterPoints) ? (tc.back() - tc.front()) / kMaxScatterPoints : 0.0;
  for (size_t k = 0; k < tc.size(); ++k) {
    if (k + 1 < tc.size() && tc[k + 1] == tc[k]) continue;  // the last of equal values
    if (k + 1 < tc.size() && min_step > 0 && e.x.size() > 1 && tc[k] - e.x.back() < min_step) continue;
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

bool PerValue(const StudyRows& t, size_t c, bool grid) {
  if (grid) return true;
  std::set<double> distinct;
  for (const auto& r : t.rows) {
    if (!Ran(r)) continue;
    distinct.insert(r.varied[c]);
    if (static_cast<int>(distinct.size()) > kMaxPerValue) return false;
  }
  return true;
}

std::vector<KeyBin> BinByColumn(const StudyRows& t, size_t c, bool per_value, double wing_span_m) {
  std::vector<const StudyRow*> rows;
  rows.reserve(t.rows.size());
  for (const auto& r : t.rows) rows.push_back(&r);
  return BinByColumn(rows, c, per_value, wing_span_m);
}

std::vector<KeyBin> BinByColumn(const std::vector<const StudyRow*>& rows, size_t c, bool per_value, double wing_span_m) {
  std::vector<const StudyRow*> ran;
  ran.reserve(rows.size());
  for (const StudyRow* r : rows) {
    if (Ran(*r)) ran.push_back(r);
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
      if (const std::optional<double>& d = ran[i]->min_separation_m) {
        ++k.with_separation;
        k.below_wing_span += *d < wing_span_m;
        k.min_separation_m = std::min(k.min_separation_m.value_or(*d), *d);
      }
    }
    if (k.with_separation > 0) {
      k.below_share = static_cast<double>(k.below_wing_span) / static_cast<double>(k.with_separation);
      const stats::Interval b = stats::WilsonInterval(k.below_wing_span, k.with_separation);
      k.below_lo = b.lo;
      k.below_hi = b.hi;
    }
    k.lo = xs.front();
    k.hi = xs.back();
    k.x = per_value ? xs.front() : *MedianOf(xs);
    k.share = static_cast<double>(k.converged) / static_cast<double>(k.ran);
    const stats::Interval w = stats::WilsonInterval(k.converged, k.ran);
    k.share_lo = w.lo;
    k.share_hi = w.hi;
    k.t_median_s = QuantileCountingNever(tc, k.ran);
    k.t_q25_s = QuantileCountingNever(tc, k.ran, 0.25);
    k.t_q75_s = QuantileCountingNever(tc, k.ran, 0.75);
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
      ++h.with_separation;
      h.min_separation_m = std::min(h.min_separation_m.value_or(*r.min_separation_m), *r.min_separation_m);
      if (*r.min_separation_m < s.wing_span_m) ++h.below_wing_span;
    }
  }
  for (size_t c = 0; c < cells.size(); ++c) {
    cells[c].t_median_s = MedianOf(tc[c]);
    cells[c].t_median_all_s = QuantileCountingNever(tc[c], cells[c].ran);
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

// What the variants that ran did, over the whole study.
struct StudyTotals {
  long ran = 0, converged = 0;
  long below = 0;               // closest approach below the wing span
  std::vector<double> tc, sep;  // t_converged_s of the converged; min_separation_m where known
};

StudyTotals Totals(const StudyFolderData& s) {
  StudyTotals n;
  for (const auto& r : s.table.rows) {
    if (!Ran(r)) continue;
    ++n.ran;
    if (r.converged && r.t_converged_s) ++n.converged, n.tc.push_back(*r.t_converged_s);
    if (r.min_separation_m) {
      n.sep.push_back(*r.min_separation_m);
      n.below += *r.min_separation_m < s.wing_span_m;
    }
  }
  return n;
}

// A figure of one panel and no legend.
Figure OnePanelFigure(const std::string& name, const std::string& title, const std::string& x_label,
                      const Panel& p) {
  Figure f{name, title, x_label, {}};
  f.panels.push_back(p);
  f.legend = false;
  return f;
}

// t_converged_ecdf: the share converged by each time, the share in all marked.
Figure EcdfFigure(const StudyFolderData& s, const StudyTotals& n) {
  const std::string of = std::to_string(n.ran) + " variants that ran";
  const double share = n.ran ? 100.0 * n.converged / n.ran : 0.0;
  Panel p;
  p.y_label = "converged by then (%)";
  p.series.push_back(EcdfSeries(s.table));
  p.refs.push_back({false, share, "converged in all: " + F("%.1f", share) + " %", {0.3f, 0.3f, 0.3f}, LineStyle::kDashed, true});
  p.y_fixed = std::make_pair(0.0, 105.0);
  return OnePanelFigure("t_converged_ecdf", "Time to converge: empirical CDF over the " + of,
                        "t_converged (s)", p);
}

// t_converged_hist: a histogram of the converged variants' times.
Figure ConvergenceHistogramFigure(const StudyTotals& n) {
  Panel p;
  p.y_label = "variants";
  p.series.push_back(HistogramSeries(n.tc, "t_converged", kBlue));
  return OnePanelFigure("t_converged_hist",
                        "Time to converge (" + std::to_string(n.converged) + " of " +
                            std::to_string(n.ran) + " converged)",
                        "t_converged (s)", p);
}

// min_separation_hist: a histogram of the closest approaches, the wing span marked.
Figure SeparationHistogramFigure(const StudyFolderData& s, const StudyTotals& n) {
  Panel p;
  p.y_label = "variants";
  p.series.push_back(HistogramSeries(n.sep, "min separation", kDark));
  p.refs.push_back({true, s.wing_span_m, "wing span " + F("%.2f", s.wing_span_m) + " m", kRed, LineStyle::kDashed});
  return OnePanelFigure("min_separation_hist",
                        "Closest approach per variant (" + std::to_string(n.below) + " of " +
                            std::to_string(n.sep.size()) + " below the wing span)",
                        "minimum separation (m)", p);
}

}  // namespace

std::vector<Series> DensitySeries(const std::vector<double>& x, const std::vector<double>& y) {
  const auto [x0, x1] = std::minmax_element(x.begin(), x.end());
  const auto [y0, y1] = std::minmax_element(y.begin(), y.end());
  const double wx = (*x1 - *x0) / kDensityCellsX, wy = (*y1 - *y0) / kDensityCellsY;
  auto cell = [](double v, double lo, double w, int n) { return w > 0 ? std::min(n - 1, static_cast<int>((v - lo) / w)) : 0; };
  std::vector<long> counts(static_cast<size_t>(kDensityCellsX * kDensityCellsY), 0);
  for (size_t k = 0; k < x.size(); ++k) {
    ++counts[static_cast<size_t>(cell(y[k], *y0, wy, kDensityCellsY) * kDensityCellsX + cell(x[k], *x0, wx, kDensityCellsX))];
  }
  // Light to dark blue, one series per decade of the count.
  const Eigen::Vector3f light{0.75f, 0.85f, 0.95f};
  std::vector<Series> out;
  const long most = *std::max_element(counts.begin(), counts.end());
  for (long lo = 1; lo <= most; lo *= 10) {
    Series d;
    d.label = lo == 1 ? "1-9 per cell" : std::to_string(lo) + "-" + std::to_string(10 * lo - 1) + " per cell";
    const float f = std::min(1.0f, static_cast<float>(std::log10(static_cast<double>(lo))) / 3.0f);
    d.color = light + f * (kBlue - light);
    d.markers_only = true;
    d.symbol = "\u25A0";  // a filled square
    d.symbol_scale = 0.8;
    for (int j = 0; j < kDensityCellsY; ++j) {
      for (int i = 0; i < kDensityCellsX; ++i) {
        const long c = counts[static_cast<size_t>(j * kDensityCellsX + i)];
        if (c < lo || c >= 10 * lo) continue;
        d.x.push_back(*x0 + (i + 0.5) * wx);
        d.y.push_back(*y0 + (j + 0.5) * wy);
      }
    }
    if (!d.x.empty()) out.push_back(std::move(d));  // no cell of that decade: not in the legend
  }
  return out;
}

namespace {

// min_separation_vs_t_converged: a point per converged variant, the wing
// span marked; above kMaxScatterPoints, the points binned (DensitySeries).
Figure SeparationVsConvergenceFigure(const StudyFolderData& s, const StudyTotals& n) {
  Panel p;
  p.y_label = "minimum separation (m)";
  Series sc;
  sc.label = "variant";
  sc.color = kBlue;
  sc.markers_only = true;
  for (const auto& r : s.table.rows) {
    if (!Ran(r) || !r.converged || !r.t_converged_s || !r.min_separation_m) continue;
    sc.x.push_back(*r.t_converged_s);
    sc.y.push_back(*r.min_separation_m);
  }
  const bool binned = sc.x.size() > static_cast<size_t>(kMaxScatterPoints);
  if (binned) {
    p.series = DensitySeries(sc.x, sc.y);
    p.refs_on_top = true;
  } else {
    p.series.push_back(sc);
  }
  p.refs.push_back({false, s.wing_span_m, "wing span " + F("%.2f", s.wing_span_m) + " m", kRed, LineStyle::kDashed});
  Figure f = OnePanelFigure(
      "min_separation_vs_t_converged",
      "Closest approach against time to converge (" + std::to_string(n.converged) + " converged" +
          (binned ? ", binned" : "") + ")",
      "t_converged (s)", p);
  f.legend = binned;
  return f;
}

// What a heat map shows of a cell: its value (none: drawn grey) and its text.
std::optional<double> MedianTime(const HeatCell& c) { return c.t_median_all_s; }
std::string MedianTimeText(const HeatCell& c) {
  const std::string n = std::to_string(c.converged) + "/" + std::to_string(c.ran) + " conv.";
  return (c.t_median_all_s ? F("%.1f s", *c.t_median_all_s) : std::string("never")) + "\n" + n;
}
std::optional<double> BelowSpanPercent(const HeatCell& c) {
  if (c.with_separation == 0) return std::nullopt;
  return 100.0 * static_cast<double>(c.below_wing_span) / static_cast<double>(c.with_separation);
}
std::string BelowSpanText(const HeatCell& c) {
  const std::optional<double> p = BelowSpanPercent(c);
  return (p ? F("%.0f %%", *p) : std::string("-")) + "\n" + std::to_string(c.below_wing_span) + "/" +
         std::to_string(c.with_separation);
}
std::optional<double> SaturationPercent(const HeatCell& c) {
  return c.saturation_median ? std::optional<double>(100 * *c.saturation_median) : std::nullopt;
}
std::string SaturationText(const HeatCell& c) {
  return c.saturation_median ? F("%.1f %%", 100 * *c.saturation_median) : std::string("-");
}
std::optional<double> SmallestSeparation(const HeatCell& c) { return c.min_separation_m; }
std::string SmallestSeparationText(const HeatCell& c) {
  return (c.min_separation_m ? F("%.2f m", *c.min_separation_m) : std::string("-")) + "\n" +
         std::to_string(c.below_wing_span) + "/" + std::to_string(c.ran) + " below span";
}

// The heat maps drawn for each pair of grid keys, in order.
struct HeatMapKind {
  const char* stem;
  const char* title;
  const char* bar_label;
  std::optional<double> (*value)(const HeatCell&);
  std::string (*text)(const HeatCell&);
  bool share = false;  ///< a percentage: the colour bar spans 0 to 100 %
};
const HeatMapKind kHeatMaps[] = {
    {"heat_t_converged", "Median time to converge (not converged: never)", "median t_converged (s)", MedianTime,
     MedianTimeText},
    {"heat_saturation", "Median share of saturated input samples", "median input saturation (%)",
     SaturationPercent, SaturationText},
    {"heat_min_separation", "Smallest separation", "smallest separation (m)", SmallestSeparation,
     SmallestSeparationText},
    {"heat_below_span", "Share of variants closer than the wing span", "closer than the wing span (%)", BelowSpanPercent,
     BelowSpanText, true}};

// A heat map of kind k over grid keys a (x) and b (y), from their cells.
Figure HeatMapFigure(const StudyFolderData& s, size_t a, size_t b,
                     const std::vector<HeatCell>& cells, const HeatMapKind& k) {
  const std::string pair = ColumnStem(s.grid[a].axis_label) + "_x_" + ColumnStem(s.grid[b].axis_label);
  const std::string over = s.grid.size() > 2 ? " (over the other grid keys)" : "";
  Panel p;
  p.y_label = s.grid[b].axis_label;
  HeatMap h;
  h.x_ticks = s.grid[a].labels;
  h.y_ticks = s.grid[b].labels;
  h.value_label = k.bar_label;
  if (k.share) h.range = std::make_pair(0.0, 100.0);  // 0 % is the bottom of the bar, never its middle
  for (const HeatCell& cell : cells) {
    const std::optional<double> v = k.value(cell);
    h.values.push_back(v ? *v : std::numeric_limits<double>::quiet_NaN());
    h.cell_text.push_back(k.text(cell));
  }
  p.heat_map = h;
  return OnePanelFigure(std::string(k.stem) + "_" + pair, k.title + over, s.grid[a].axis_label, p);
}

// The heat maps over each pair of grid keys with two values or more each.
void AddHeatMapFigures(const StudyFolderData& s, std::vector<Figure>& figs) {
  for (size_t a = 0; a < s.grid.size(); ++a) {
    for (size_t b = a + 1; b < s.grid.size(); ++b) {
      if (s.grid[a].labels.size() < 2 || s.grid[b].labels.size() < 2) continue;
      const std::vector<HeatCell> cells = HeatCells(s, a, b);
      for (const HeatMapKind& k : kHeatMaps) figs.push_back(HeatMapFigure(s, a, b, cells, k));
    }
  }
}

// The number of grid points (1 without a grid).
size_t GridPoints(const StudyFolderData& s) {
  size_t n = 1;
  for (const auto& g : s.grid) n *= g.labels.size();
  return n;
}

// The columns in figure order: grid keys, then the other keys, then per-UAV keys.
std::vector<size_t> ColumnFigureOrder(const StudyFolderData& s) {
  std::vector<size_t> order;
  for (int pass = 0; pass < 3; ++pass) {
    for (size_t c = 0; c < s.columns.size(); ++c) {
      const bool uav = s.columns[c].key.rfind("uav.", 0) == 0;
      if ((pass == 0 && s.columns[c].grid) || (pass == 1 && !s.columns[c].grid && !uav) || (pass == 2 && !s.columns[c].grid && uav)) {
        order.push_back(c);
      }
    }
  }
  return order;
}

// Whether column c is set together with an earlier one of its key (a scalar
// range or grid value on a 3-vector) in every row: its figure would repeat that one's.
bool RepeatsEarlierColumn(const StudyFolderData& s, size_t c) {
  const StudyRows& t = s.table;
  for (size_t e = 0; e < c; ++e) {
    if (s.columns[e].key != s.columns[c].key) continue;
    const auto alike = [&](const StudyRow& r) { return r.varied[e] == r.varied[c]; };
    if (std::all_of(t.rows.begin(), t.rows.end(), alike)) return true;
  }
  return false;
}

// The rows a column's series are drawn from: the whole study (unlabelled),
// or with per_point each of the grid_points grid points, labelled by its
// values. Pointers into s.table: the rows are not copied.
std::vector<std::pair<std::string, std::vector<const StudyRow*>>> SeriesRows(const StudyFolderData& s, bool per_point,
                                                                                     size_t grid_points) {
  std::vector<std::pair<std::string, std::vector<const StudyRow*>>> parts;
  if (!per_point) {
    parts.emplace_back();
    for (const auto& r : s.table.rows) parts.back().second.push_back(&r);
    return parts;
  }
  for (size_t g = 0; g < grid_points; ++g) parts.emplace_back(GridPointLabel(s, g), std::vector<const StudyRow*>{});
  for (const auto& r : s.table.rows) {
    const size_t g = static_cast<size_t>(r.index / std::max(1L, s.samples));
    if (g < grid_points) parts[g].second.push_back(&r);
  }
  return parts;
}

// Of each bin: the smallest separation into smallest, the share closer than
// the wing span (with its interval) into below.
void SeparationSeries(const std::vector<KeyBin>& bins, Series& smallest, Series& below) {
  for (const auto& b : bins) {
    if (!b.min_separation_m) continue;
    smallest.x.push_back(b.x);
    smallest.y.push_back(*b.min_separation_m);
    below.x.push_back(b.x);
    below.y.push_back(100 * b.below_share);
    below.y_lo.push_back(100 * b.below_lo);
    below.y_hi.push_back(100 * b.below_hi);
  }
}

// The share converged (with its interval) of each bin into share, the median
// t_converged (with its quartiles) of each bin with one into median.
void ShareAndMedianSeries(const std::vector<KeyBin>& bins, Series& share, Series& median) {
  for (const auto& b : bins) {
    share.x.push_back(b.x);
    share.y.push_back(100 * b.share);
    share.y_lo.push_back(100 * b.share_lo);
    share.y_hi.push_back(100 * b.share_hi);
    if (!b.t_median_s) continue;  // never: fewer than about half converged
    median.x.push_back(b.x);
    median.y.push_back(*b.t_median_s);
    median.y_lo.push_back(*b.t_q25_s);
    median.y_hi.push_back(b.t_q75_s.value_or(*b.t_median_s));  // a 75 % point of never: no upper bar
  }
}

// The names of a categorical grid column's values (its x axis), or none.
std::vector<std::string> CategoryNames(const StudyFolderData& s, const StudyColumn& col) {
  for (const StudyGridAxis& g : s.grid) {
    if (col.grid && g.key == col.key && g.categorical) return g.labels;
  }
  return {};
}

bool NoPoints(const Panel& p) {
  return std::all_of(p.series.begin(), p.series.end(), [](const Series& x) { return x.x.empty(); });
}

// by_<column c>: the share converged, the median t_converged, the smallest
// separation and the share closer than the wing span against the column, a
// series per grid point with per_point; none when no series has two points.
// The separation panels are left out when no variant recorded one.
std::optional<Figure> ColumnFigure(const StudyFolderData& s, size_t c, bool per_point,
                                   size_t grid_points) {
  const StudyColumn& col = s.columns[c];
  const bool per_value = PerValue(s.table, c, col.grid);
  const auto parts = SeriesRows(s, per_point && !col.grid, grid_points);
  Panel sp, tp, mp, bp;
  sp.y_label = "converged (%)";
  sp.log_x = tp.log_x = mp.log_x = bp.log_x = col.log_scale;
  sp.y_fixed = bp.y_fixed = std::make_pair(-3.0, 105.0);
  tp.y_label = "median t_conv. (s)";
  mp.y_label = "min sep. (m)";
  bp.y_label = "below span (%)";
  mp.refs.push_back({false, s.wing_span_m, "wing span " + F("%.2f", s.wing_span_m) + " m", kRed, LineStyle::kDashed});
  std::vector<std::vector<KeyBin>> binned;
  size_t most_bins = 0;
  for (const auto& part : parts) {
    binned.push_back(BinByColumn(part.second, c, per_value, s.wing_span_m));
    if (binned.back().size() > most_bins) most_bins = binned.back().size();
  }
  for (size_t k = 0; k < parts.size(); ++k) {
    Series share, median, smallest, below;
    share.label = median.label = smallest.label = below.label = parts[k].first;
    share.color = parts.size() == 1 ? kBlue : kTableau[k % 10];
    median.color = parts.size() == 1 ? kOrange : share.color;
    smallest.color = below.color = parts.size() == 1 ? kRed : share.color;
    share.markers = median.markers = smallest.markers = below.markers = true;
    ShareAndMedianSeries(binned[k], share, median);
    SeparationSeries(binned[k], smallest, below);
    sp.series.push_back(share);
    tp.series.push_back(median);
    mp.series.push_back(smallest);
    bp.series.push_back(below);
  }
  if (most_bins < 2) return std::nullopt;
  sp.x_ticks = tp.x_ticks = mp.x_ticks = bp.x_ticks = CategoryNames(s, col);
  if (NoPoints(tp)) {
    const bool any = std::any_of(s.table.rows.begin(), s.table.rows.end(), [](const StudyRow& r) { return r.converged; });
    tp.note = any ? "under half converged at every value" : "no variant converged";
  }
  const std::string how = per_value ? "per value" : (parts.size() > 1 ? "binned per grid point" : std::to_string(most_bins) + " equal-count bins");
  Figure f{"by_" + ColumnStem(col.name), "Against " + col.name + " (" + how + ")", col.name, {sp, tp}};
  if (!NoPoints(mp)) {
    // Four panels: a taller page, and labels that fit a quarter of it.
    f.panels[1].y_label = "median t (s)";
    f.panels.insert(f.panels.end(), {mp, bp});
    f.height_scale = 1.5;
  }
  f.legend = parts.size() > 1;
  return f;
}

// Share converged and median t_converged against each varied column, in
// ColumnFigureOrder. A column not of the grid gets one series per grid
// point when there are 2 to kMaxGridSeries.
void AddColumnFigures(const StudyFolderData& s, std::vector<Figure>& figs) {
  const size_t grid_points = GridPoints(s);
  const bool per_point = !s.grid.empty() && grid_points >= 2 && grid_points <= static_cast<size_t>(kMaxGridSeries);
  for (size_t c : ColumnFigureOrder(s)) {
    if (RepeatsEarlierColumn(s, c)) continue;
    std::optional<Figure> f = ColumnFigure(s, c, per_point, grid_points);
    if (f) figs.push_back(std::move(*f));
  }
}

}  // namespace

std::vector<Figure> BuildStudyFigures(const StudyFolderData& s) {
  std::vector<Figure> figs;
  const StudyTotals n = Totals(s);
  if (!n.tc.empty()) {
    figs.push_back(EcdfFigure(s, n));
    figs.push_back(ConvergenceHistogramFigure(n));
  }
  if (!n.sep.empty()) figs.push_back(SeparationHistogramFigure(s, n));
  if (!n.tc.empty()) figs.push_back(SeparationVsConvergenceFigure(s, n));
  AddHeatMapFigures(s, figs);
  AddColumnFigures(s, figs);
  return figs;
}

}  // namespace uavform::figures
