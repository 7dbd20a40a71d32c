// Study figures and report: every plotted series against an independent
// recomputation from results.csv (parsed here with its own reader; the
// Wilson interval, quantiles, bins and orderings written out again here),
// the figure files valid and not blank, the report's numbers against
// study.json, and its worst / best lists.

#include "figures/study_report.hpp"

#include <gtest/gtest.h>
#include <csignal>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "figures/plot_layout.hpp"
#include "figures/study_figure_data.hpp"
#include "image/png_io.hpp"
#include "io/interrupt.hpp"
#include "study/results_table.hpp"
#include "study/study_runner.hpp"
#include "../test_files.hpp"

namespace uavform::figures {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::Slurp;
using ::uavform::test::TempDir;
using nlohmann::json;

constexpr double kTol = 1e-12;

// --- An independent reading of results.csv -------------------------------

struct Row {
  long index = 0;
  std::map<std::string, std::string> f;  // column -> text
  bool ran() const { return f.at("status") != "invalid"; }
  bool converged() const { return f.at("converged") == "1"; }
  double num(const std::string& c) const { return std::stod(f.at(c)); }
  bool has(const std::string& c) const { return !f.at(c).empty(); }
};
struct Csv {
  std::vector<std::string> header;
  std::vector<Row> rows;
};

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

Csv ReadCsv(const fs::path& p) {
  Csv c;
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  c.header = SplitCsvLine(line);
  while (std::getline(in, line)) {
    const auto v = SplitCsvLine(line);
    EXPECT_EQ(v.size(), c.header.size()) << line;
    Row r;
    for (size_t i = 0; i < v.size() && i < c.header.size(); ++i) r.f[c.header[i]] = v[i];
    r.index = std::stol(r.f.at("index"));
    c.rows.push_back(r);
  }
  return c;
}

// The Wilson score interval, written out again (95 %: z = 1.96).
std::pair<double, double> Wilson(double k, double n) {
  const double z = 1.959963984540054, p = k / n;
  const double centre = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double half = z / (1 + z * z / n) * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

// numpy's default percentile (linear, type 7).
double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double h = (v.size() - 1) * p;
  const size_t i = static_cast<size_t>(h);
  return i + 1 < v.size() ? v[i] + (h - i) * (v[i + 1] - v[i]) : v.back();
}

const Figure& Find(const std::vector<Figure>& figs, const std::string& name) {
  for (const auto& f : figs) {
    if (f.name == name) return f;
  }
  throw std::runtime_error("no figure " + name);
}
bool Has(const std::vector<Figure>& figs, const std::string& name) {
  return std::any_of(figs.begin(), figs.end(), [&](const Figure& f) { return f.name == name; });
}

// --- Hand-made study folders ----------------------------------------------

// A results table with every status: invalid, envelope exits, runs that
// never converged, and convergence times on the 0.02 s control grid (ties).
study::VariantRow MakeRow(long i, const std::vector<double>& varied) {
  study::VariantRow r;
  r.index = i;
  r.varied = varied;
  if (i % 17 == 3) {
    r.status = "invalid";
    r.message = "game.d: K = 1 - N C D must be positive";
    return r;
  }
  r.status = i % 13 == 5 ? "envelope_exit" : "completed";
  if (r.status == "completed" && i % 5 != 1) {
    r.converged = true;
    r.t_converged_s = 20.0 + (i * 37 % 90) * 0.02 * 10;  // multiples of 0.2 s: ties between rows
  }
  if (r.status == "envelope_exit") r.message = "UAV s2 left the envelope at t = 3 s";
  r.w_final_max_m2 = 0.5;
  r.min_separation_m = 0.5 + (i * 53 % 100) * 0.1;
  r.min_separation_t_s = 4.0;
  r.input_saturation_fraction = (i * 29 % 100) / 200.0;
  r.assignment_cost_m = 100;
  r.optimal_assignment_cost_m = 90;
  r.leader = "s4";
  r.pi_iterations_mean = 30;
  r.pi_iterations_max = 60;
  r.pi_unconverged_calls = 0;
  return r;
}

json StudyJson(const std::string& name, long samples, long variants, const json& grid, const json& random, const std::vector<long>& kept) {
  json j;
  j["study"] = {{"name", name},       {"description", "a hand-made study"}, {"source", "/x/" + name + ".toml"}, {"base", "paper_hexagon"},
                {"base_source", "paper_hexagon (built-in)"}, {"samples", samples}, {"seed", 9}, {"variants", variants},
                {"grid_points", variants / samples}, {"grid", grid}, {"random", random}, {"cloud", nullptr}};
  j["aggregates"] = {{"variants", variants},
                     {"ran", 0},
                     {"converged", 0},
                     {"share_converged", 0.5},
                     {"share_converged_wilson95", {0.25, 0.75}},
                     {"t_converged_s", nullptr},
                     {"min_separation_m", nullptr},
                     {"wing_span_m", 3.658},
                     {"below_wing_span", 0},
                     {"statuses", {{"completed", variants}}}};
  j["kept"] = kept;
  return j;
}

// 120 variants, random keys only: a log-uniform scalar, an integer with
// many ties and a column with six values.
TempDir RandomStudy() {
  TempDir d("random");
  study::ResultsTable t;
  t.varied_columns = {"game.weight_scale", "game.max_iterations", "autopilot.kd[0]"};
  for (long i = 0; i < 120; ++i) {
    const double u = std::fmod(i * 0.6180339887498949, 1.0);
    t.rows.push_back(MakeRow(i, {std::pow(10.0, -2 + 2 * u), 10.0 + (i * 7 % 40), 100.0 + 50.0 * (i % 6)}));
  }
  study::WriteResults(d / "results.csv", t);
  const json random = json::array({{{"key", {{"key", "game.weight_scale"}, {"kind", "number"}, {"per_uav", false}}},
                                    {"distribution", "log_uniform"}, {"params", {0.01, 1.0}}},
                                   {{"key", {{"key", "game.max_iterations"}, {"kind", "integer"}, {"per_uav", false}}},
                                    {"distribution", "uniform"}, {"params", {10, 50}}},
                                   {{"key", {{"key", "autopilot.kd"}, {"kind", "vector3"}, {"per_uav", false}}},
                                    {"distribution", "uniform"}, {"params", {100, 350}}}});
  std::ofstream(d / "study.json") << StudyJson("rand", 120, 120, json::array(), random, {}).dump(2);
  return d;
}

// A 3 x 2 grid, 8 samples per point, and a per-UAV jitter of two UAVs.
TempDir GridStudy() {
  TempDir d("grid");
  study::ResultsTable t;
  t.varied_columns = {"limiter.dv_max_mps", "game.weight_scale", "uav[a].position_m[0]", "uav[b].position_m[0]"};
  const double dv[3] = {2, 3, 5}, ws[2] = {0.01, 1.0};
  for (long i = 0; i < 48; ++i) {
    const long g = i / 8;
    t.rows.push_back(MakeRow(i, {dv[g / 2], ws[g % 2], 0.37 * i, -10 + 0.3 * i}));
  }
  study::WriteResults(d / "results.csv", t);
  const json grid = json::array({{{"key", {{"key", "limiter.dv_max_mps"}, {"kind", "number"}, {"per_uav", false}}}, {"values", {{2.0}, {3.0}, {5.0}}}},
                                 {{"key", {{"key", "game.weight_scale"}, {"kind", "number"}, {"per_uav", false}}}, {"values", {{0.01}, {1.0}}}}});
  const json random = json::array({{{"key", {{"key", "uav.position_m"}, {"kind", "vector3"}, {"per_uav", true}}},
                                    {"distribution", "jitter_normal_m"}, {"params", {1.0, 1.0, 1.0}}}});
  // Kept: 31 (an envelope exit, in the worst list) has its run folder, 40 not.
  std::ofstream(d / "study.json") << StudyJson("grid", 8, 48, grid, random, {31, 40}).dump(2);
  fs::create_directories(d / "runs" / "31");
  std::ofstream(d / "runs" / "31" / "trajectory.csv") << "t_s\n";
  return d;
}

// --- Series against the recomputation ------------------------------------

TEST(StudyFigures, EcdfStepsAreTheSortedTimesOverTheVariantsThatRan) {
  const TempDir d = RandomStudy();
  const StudyFolderData s = LoadStudyFolderData(d);
  const Csv csv = ReadCsv(d / "results.csv");
  long ran = 0;
  std::vector<double> t;
  for (const Row& r : csv.rows) {
    ran += r.ran();
    if (r.ran() && r.converged()) t.push_back(r.num("t_converged_s"));
  }
  std::sort(t.begin(), t.end());
  std::vector<double> x = {t.front()}, y = {0.0};
  for (double v : std::set<double>(t.begin(), t.end())) {
    x.push_back(v);
    y.push_back(100.0 * std::count_if(t.begin(), t.end(), [&](double w) { return w <= v; }) / ran);
  }
  ASSERT_LT(x.size(), t.size() + 1) << "the test wants ties";
  const auto figs = BuildStudyFigures(s);
  const Figure& f = Find(figs, "t_converged_ecdf");
  const Series& e = f.panels[0].series[0];
  EXPECT_TRUE(e.steps);
  EXPECT_EQ(e.x, x);
  ASSERT_EQ(e.y.size(), y.size());
  for (size_t k = 0; k < y.size(); ++k) EXPECT_NEAR(e.y[k], y[k], kTol) << k;
  // It ends at the share converged, which the dashed line marks.
  EXPECT_NEAR(f.panels[0].refs[0].value, 100.0 * t.size() / ran, kTol);
}

// Counts in [edges[k], edges[k + 1]) and the properties the bins promise.
void CheckHistogram(const Series& h, const std::vector<double>& values) {
  ASSERT_TRUE(h.histogram);
  ASSERT_EQ(h.x.size(), h.y.size() + 1);
  const double w = h.x[1] - h.x[0];
  // A 1, 2 or 5 x 10^k width, edges on its multiples.
  const double e = std::floor(std::log10(w) + 1e-9), m = w / std::pow(10.0, e);
  EXPECT_TRUE(std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 5) < 1e-9) << w;
  for (size_t k = 0; k + 1 < h.x.size(); ++k) {
    EXPECT_NEAR(h.x[k + 1] - h.x[k], w, 1e-9 * std::max(1.0, std::abs(h.x[k])));
    EXPECT_NEAR(std::remainder(h.x[k], w), 0.0, 1e-9 * std::max(1.0, std::abs(h.x[k])));
  }
  const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
  EXPECT_LE(h.x.front(), *mn);
  EXPECT_GT(h.x[1], *mn);
  EXPECT_GT(h.x.back(), *mx);
  EXPECT_LE(h.x[h.x.size() - 2], *mx);
  // No other 1, 2, 5 x 10^k width gives a bin count nearer clamp(ceil(sqrt(n)), 5, 30).
  const double target = std::clamp(std::ceil(std::sqrt(values.size())), 5.0, 30.0);
  for (int k = -4; k <= 4; ++k) {
    for (double mm : {1.0, 2.0, 5.0}) {
      const double w2 = mm * std::pow(10.0, k);
      const double n2 = std::floor(*mx / w2) - std::floor(*mn / w2) + 1;
      EXPECT_LE(std::abs(static_cast<double>(h.y.size()) - target), std::abs(n2 - target)) << "width " << w2 << " is nearer";
    }
  }
  for (size_t k = 0; k < h.y.size(); ++k) {
    const long n = std::count_if(values.begin(), values.end(), [&](double v) { return h.x[k] <= v && v < h.x[k + 1]; });
    EXPECT_EQ(h.y[k], n) << "bin " << k << " [" << h.x[k] << ", " << h.x[k + 1] << ")";
  }
}

TEST(StudyFigures, HistogramCountsAreTheValuesInEachBin) {
  const TempDir d = RandomStudy();
  const StudyFolderData s = LoadStudyFolderData(d);
  const Csv csv = ReadCsv(d / "results.csv");
  std::vector<double> t, sep;
  long below = 0;
  for (const Row& r : csv.rows) {
    if (!r.ran()) continue;
    if (r.converged()) t.push_back(r.num("t_converged_s"));
    sep.push_back(r.num("min_separation_m"));
    below += r.num("min_separation_m") < 3.658;
  }
  const auto figs = BuildStudyFigures(s);
  CheckHistogram(Find(figs, "t_converged_hist").panels[0].series[0], t);
  const Figure& hs = Find(figs, "min_separation_hist");
  CheckHistogram(hs.panels[0].series[0], sep);
  ASSERT_EQ(hs.panels[0].refs.size(), 1u);
  EXPECT_TRUE(hs.panels[0].refs[0].vertical);
  EXPECT_DOUBLE_EQ(hs.panels[0].refs[0].value, 3.658);  // the wing span
  EXPECT_NE(hs.title.find(std::to_string(below) + " of " + std::to_string(sep.size()) + " below"), std::string::npos) << hs.title;
  // Values on the edges go up a bin; one value alone gets one bin around it.
  const Histogram edge = MakeHistogram({1.0, 2.0, 2.0, 3.0, 4.0, 5.0, 6.0});
  EXPECT_EQ(edge.edges, (std::vector<double>{1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(edge.counts, (std::vector<long>{1, 2, 1, 1, 1, 1}));
  const Histogram one = MakeHistogram({27.96});
  ASSERT_EQ(one.counts, std::vector<long>{1});
  EXPECT_LE(one.edges[0], 27.96);
  EXPECT_GT(one.edges[1], 27.96);
}

TEST(StudyFigures, ScatterIsEveryConvergedVariant) {
  const TempDir d = RandomStudy();
  const Csv csv = ReadCsv(d / "results.csv");
  std::vector<std::pair<double, double>> want, got;
  for (const Row& r : csv.rows) {
    if (r.ran() && r.converged()) want.push_back({r.num("t_converged_s"), r.num("min_separation_m")});
  }
  const auto figs = BuildStudyFigures(LoadStudyFolderData(d));
  const Series& sc = Find(figs, "min_separation_vs_t_converged").panels[0].series[0];
  for (size_t k = 0; k < sc.x.size(); ++k) got.push_back({sc.x[k], sc.y[k]});
  EXPECT_EQ(got, want);
}

// Equal-count bins, recomputed: the variants that ran sorted by the value,
// cut at floor(b n / bins), each cut moved up past equal values.
struct Bin {
  std::vector<const Row*> rows;
};
std::vector<Bin> EqualCountBins(const Csv& csv, const std::string& col) {
  std::vector<const Row*> ran;
  for (const Row& r : csv.rows) {
    if (r.ran()) ran.push_back(&r);
  }
  std::stable_sort(ran.begin(), ran.end(), [&](const Row* a, const Row* b) { return a->num(col) < b->num(col); });
  const size_t n = ran.size(), bins = std::min<size_t>(10, std::max<size_t>(1, n / 20));
  std::vector<Bin> out;
  size_t begin = 0;
  for (size_t b = 1; b <= bins; ++b) {
    size_t end = b == bins ? n : b * n / bins;
    while (end < n && ran[end]->num(col) == ran[end - 1]->num(col)) ++end;
    if (end <= begin) continue;
    out.push_back({{ran.begin() + begin, ran.begin() + end}});
    begin = end;
  }
  return out;
}
std::vector<Bin> PerValueBins(const Csv& csv, const std::string& col, const std::function<bool(const Row&)>& keep = {}) {
  std::map<double, Bin> by;
  for (const Row& r : csv.rows) {
    if (r.ran() && (!keep || keep(r))) by[r.num(col)].rows.push_back(&r);
  }
  std::vector<Bin> out;
  for (auto& [v, b] : by) out.push_back(b);
  return out;
}

// The share/median figure of a column against the bins.
void CheckByFigure(const Figure& f, size_t series, const std::vector<Bin>& bins, const std::string& col, bool median_x) {
  const Series& share = f.panels[0].series.at(series);
  const Series& med = f.panels[1].series.at(series);
  ASSERT_EQ(share.x.size(), bins.size()) << f.name;
  size_t m = 0;
  for (size_t k = 0; k < bins.size(); ++k) {
    std::vector<double> xs, t;
    long conv = 0;
    for (const Row* r : bins[k].rows) {
      xs.push_back(r->num(col));
      if (r->converged()) ++conv, t.push_back(r->num("t_converged_s"));
    }
    const double n = static_cast<double>(bins[k].rows.size());
    EXPECT_NEAR(share.x[k], median_x ? Percentile(xs, 0.5) : xs.front(), kTol) << f.name << " bin " << k;
    EXPECT_NEAR(share.y[k], 100 * conv / n, kTol) << f.name << " bin " << k;
    const auto [lo, hi] = Wilson(conv, n);
    EXPECT_NEAR(share.y_lo[k], 100 * lo, 1e-9) << f.name << " bin " << k;
    EXPECT_NEAR(share.y_hi[k], 100 * hi, 1e-9) << f.name << " bin " << k;
    // Quantiles over the bin, a variant that did not converge counting as
    // never: h = (n - 1) p; the value at h, or between its neighbours.
    std::vector<double> all = t;
    all.resize(bins[k].rows.size(), std::numeric_limits<double>::infinity());
    std::sort(all.begin(), all.end());
    auto q = [&](double p) {
      const double h = p * static_cast<double>(all.size() - 1);
      const size_t lo = static_cast<size_t>(h);
      if (static_cast<double>(lo) == h) return all[lo];
      return std::isinf(all[lo + 1]) ? all[lo + 1] : all[lo] + (h - static_cast<double>(lo)) * (all[lo + 1] - all[lo]);
    };
    if (std::isinf(q(0.5))) continue;  // no point: fewer than about half converged
    ASSERT_LT(m, med.x.size());
    EXPECT_NEAR(med.x[m], share.x[k], kTol);
    EXPECT_NEAR(med.y[m], q(0.5), kTol) << f.name << " bin " << k;
    EXPECT_NEAR(med.y_lo[m], q(0.25), kTol) << f.name << " bin " << k;
    EXPECT_NEAR(med.y_hi[m], std::isinf(q(0.75)) ? q(0.5) : q(0.75), kTol) << f.name << " bin " << k;
    ++m;
  }
  EXPECT_EQ(med.x.size(), m) << f.name;
  // The separation panels: the smallest closest approach of each bin and the
  // share of its variants closer than the wing span, 3.658 m.
  bool any_separation = false;
  for (const Bin& b : bins) {
    for (const Row* r : b.rows) any_separation = any_separation || r->has("min_separation_m");
  }
  ASSERT_EQ(f.panels.size(), any_separation ? 4u : 2u) << f.name;
  if (!any_separation) return;
  const Series& smallest = f.panels[2].series.at(series);
  const Series& below = f.panels[3].series.at(series);
  size_t j = 0;
  for (size_t k = 0; k < bins.size(); ++k) {
    std::vector<double> sep;
    for (const Row* r : bins[k].rows) {
      if (r->has("min_separation_m")) sep.push_back(r->num("min_separation_m"));
    }
    if (sep.empty()) continue;
    ASSERT_LT(j, smallest.x.size()) << f.name;
    const long close = std::count_if(sep.begin(), sep.end(), [](double d) { return d < 3.658; });
    EXPECT_NEAR(smallest.x[j], share.x[k], kTol) << f.name << " bin " << k;
    EXPECT_DOUBLE_EQ(smallest.y[j], *std::min_element(sep.begin(), sep.end())) << f.name << " bin " << k;
    EXPECT_NEAR(below.y[j], 100.0 * close / static_cast<double>(sep.size()), kTol) << f.name << " bin " << k;
    const auto [lo, hi] = Wilson(close, static_cast<double>(sep.size()));
    EXPECT_NEAR(below.y_lo[j], 100 * lo, 1e-9) << f.name << " bin " << k;
    EXPECT_NEAR(below.y_hi[j], 100 * hi, 1e-9) << f.name << " bin " << k;
    ++j;
  }
  EXPECT_EQ(smallest.x.size(), j) << f.name;
}

TEST(StudyFigures, RandomKeysAreBinnedByEqualCountsWithTiesKeptTogether) {
  const TempDir d = RandomStudy();
  const StudyFolderData s = LoadStudyFolderData(d);
  const Csv csv = ReadCsv(d / "results.csv");
  const auto figs = BuildStudyFigures(s);
  // 113 ran: 5 bins of about 22.
  const auto ws = EqualCountBins(csv, "game.weight_scale");
  ASSERT_EQ(ws.size(), 5u);
  CheckByFigure(Find(figs, "by_game.weight_scale"), 0, ws, "game.weight_scale", true);
  EXPECT_TRUE(Find(figs, "by_game.weight_scale").panels[0].log_x) << "log_uniform is drawn on a log axis";
  // An integer key with ties: no value is split between two bins.
  const auto it = EqualCountBins(csv, "game.max_iterations");
  for (size_t k = 0; k + 1 < it.size(); ++k) EXPECT_LT(it[k].rows.back()->num("game.max_iterations"), it[k + 1].rows.front()->num("game.max_iterations"));
  CheckByFigure(Find(figs, "by_game.max_iterations"), 0, it, "game.max_iterations", true);
  EXPECT_FALSE(Find(figs, "by_game.max_iterations").panels[0].log_x);
  // Six values: one point per value.
  CheckByFigure(Find(figs, "by_autopilot.kd_0"), 0, PerValueBins(csv, "autopilot.kd[0]"), "autopilot.kd[0]", false);
  EXPECT_NE(Find(figs, "by_autopilot.kd_0").title.find("per value"), std::string::npos);
}

TEST(StudyFigures, GridKeysArePerValueAndHeatMapsRecomputeEachCell) {
  const TempDir d = GridStudy();
  const StudyFolderData s = LoadStudyFolderData(d);
  const Csv csv = ReadCsv(d / "results.csv");
  const auto figs = BuildStudyFigures(s);
  CheckByFigure(Find(figs, "by_limiter.dv_max_mps"), 0, PerValueBins(csv, "limiter.dv_max_mps"), "limiter.dv_max_mps", false);
  CheckByFigure(Find(figs, "by_game.weight_scale"), 0, PerValueBins(csv, "game.weight_scale"), "game.weight_scale", false);
  EXPECT_TRUE(Find(figs, "by_game.weight_scale").panels[0].log_x) << "grid values a factor 100 apart";
  EXPECT_FALSE(Find(figs, "by_limiter.dv_max_mps").panels[0].log_x);
  // The per-UAV jitter has 8 variants per grid point: too few to bin, no figure.
  EXPECT_FALSE(Has(figs, "by_uav_a.position_m_0"));
  // Heat maps: x = dv_max (3 values), y = weight_scale (2); the cell of
  // variant i is grid point i / 8 = 2 dv + ws.
  const Figure& ht = Find(figs, "heat_t_converged_limiter.dv_max_mps_x_game.weight_scale");
  const Figure& hs = Find(figs, "heat_saturation_limiter.dv_max_mps_x_game.weight_scale");
  const Figure& hm = Find(figs, "heat_min_separation_limiter.dv_max_mps_x_game.weight_scale");
  const Figure& hb = Find(figs, "heat_below_span_limiter.dv_max_mps_x_game.weight_scale");
  auto buf_percent = [](double p) {
    static char b[32];
    std::snprintf(b, sizeof b, "%.0f %%", p);
    return b;
  };
  ASSERT_TRUE(ht.panels[0].heat_map);
  const HeatMap& h = *ht.panels[0].heat_map;
  EXPECT_EQ(h.x_ticks, (std::vector<std::string>{"2", "3", "5"}));
  EXPECT_EQ(h.y_ticks, (std::vector<std::string>{"0.01", "1"}));
  ASSERT_EQ(h.values.size(), 6u);
  for (int dv = 0; dv < 3; ++dv) {
    for (int ws = 0; ws < 2; ++ws) {
      std::vector<double> t, sat, sep;
      long ran = 0, below = 0;
      for (const Row& r : csv.rows) {
        if (r.index / 8 != 2 * dv + ws || !r.ran()) continue;
        ++ran;
        if (r.converged()) t.push_back(r.num("t_converged_s"));
        sat.push_back(r.num("input_saturation_fraction"));
        sep.push_back(r.num("min_separation_m"));
        below += r.num("min_separation_m") < 3.658;
      }
      const size_t c = static_cast<size_t>(ws * 3 + dv);
      // The median of the cell, a variant that did not converge counting as
      // never: the middle value (odd count) or the mean of the two middle
      // ones (even), infinite if one of them is never.
      std::vector<double> all = t;
      all.resize(static_cast<size_t>(ran), std::numeric_limits<double>::infinity());
      std::sort(all.begin(), all.end());
      const size_t n = all.size();
      const double median = n % 2 ? all[n / 2] : 0.5 * (all[n / 2 - 1] + all[n / 2]);
      char text[64];
      if (std::isfinite(median)) {
        EXPECT_NEAR(h.values[c], median, kTol) << dv << " " << ws;
        std::snprintf(text, sizeof text, "%.1f s\n%zu/%ld conv.", median, t.size(), ran);
      } else {
        EXPECT_TRUE(std::isnan(h.values[c])) << dv << " " << ws << ": " << t.size() << " of " << ran << " converged";
        std::snprintf(text, sizeof text, "never\n%zu/%ld conv.", t.size(), ran);
      }
      EXPECT_EQ(h.cell_text[c], text);
      EXPECT_NEAR(hb.panels[0].heat_map->values[c], 100.0 * below / ran, kTol);
      EXPECT_EQ(hb.panels[0].heat_map->cell_text[c],
                std::string(buf_percent(100.0 * below / ran)) + "\n" + std::to_string(below) + "/" + std::to_string(ran));
      EXPECT_NEAR(hs.panels[0].heat_map->values[c], 100 * Percentile(sat, 0.5), kTol);
      EXPECT_DOUBLE_EQ(hm.panels[0].heat_map->values[c], *std::min_element(sep.begin(), sep.end()));
      EXPECT_NE(hm.panels[0].heat_map->cell_text[c].find(std::to_string(below) + "/" + std::to_string(ran) + " below"), std::string::npos);
    }
  }
}

TEST(StudyFigures, OtherKeysGetOneSeriesPerGridPoint) {
  // A 2-point grid with 60 draws each: the random key is binned per point.
  const TempDir d("per_point");
  study::ResultsTable t;
  t.varied_columns = {"game.d[0]", "game.d[1]", "game.d[2]", "cloud.n_uav"};
  for (long i = 0; i < 120; ++i) {
    const double dd = i < 60 ? 0.1 : 0.4;
    t.rows.push_back(MakeRow(i, {dd, dd, dd, 4.0 + (i * 11 % 61)}));
  }
  study::WriteResults(d / "results.csv", t);
  const json grid = json::array({{{"key", {{"key", "game.d"}, {"kind", "vector3"}, {"per_uav", false}}},
                                  {"values", {{0.1, 0.1, 0.1}, {0.4, 0.4, 0.4}}}}});
  std::ofstream(d / "study.json") << StudyJson("pp", 60, 120, grid, json::array(), {}).dump(2);
  const StudyFolderData s = LoadStudyFolderData(d);
  EXPECT_EQ(s.grid[0].labels, (std::vector<std::string>{"0.1", "0.4"}));
  EXPECT_EQ(s.grid[0].axis_label, "game.d");
  const auto figs = BuildStudyFigures(s);
  // game.d's three components are set together: one figure.
  EXPECT_TRUE(Has(figs, "by_game.d_0"));
  EXPECT_FALSE(Has(figs, "by_game.d_1"));
  EXPECT_FALSE(Has(figs, "by_game.d_2"));
  const Figure& f = Find(figs, "by_cloud.n_uav");
  ASSERT_EQ(f.panels[0].series.size(), 2u);
  EXPECT_EQ(f.panels[0].series[0].label, "d = 0.1");
  EXPECT_EQ(f.panels[0].series[1].label, "d = 0.4");
  EXPECT_TRUE(f.legend);
  const Csv csv = ReadCsv(d / "results.csv");
  for (int g = 0; g < 2; ++g) {
    Csv part;
    for (const Row& r : csv.rows) {
      if (r.index / 60 == g) part.rows.push_back(r);
    }
    CheckByFigure(f, g, EqualCountBins(part, "cloud.n_uav"), "cloud.n_uav", true);
  }
}

// A 3 x 2 grid over a string and a boolean key, 4 samples a point, that
// never converged: results.csv holds the places of the values, study.json
// their names.
TempDir CategoricalStudy() {
  TempDir d("categorical");
  study::ResultsTable t;
  t.varied_columns = {"controller.kind", "safety.enabled"};
  for (long i = 0; i < 24; ++i) {
    const long g = i / 4;
    study::VariantRow r = MakeRow(i, {static_cast<double>(g / 2), static_cast<double>(g % 2)});
    r.status = "completed";
    r.message.clear();
    r.converged = false;
    r.t_converged_s.reset();
    t.rows.push_back(r);
  }
  study::WriteResults(d / "results.csv", t);
  const json grid = json::array({{{"key", {{"key", "controller.kind"}, {"kind", "string"}, {"per_uav", false}}},
                                  {"labels", {"sng", "pd_slot", "consensus"}}, {"values", {{0.0}, {1.0}, {2.0}}}},
                                 {{"key", {{"key", "safety.enabled"}, {"kind", "boolean"}, {"per_uav", false}}},
                                  {"labels", {"false", "true"}}, {"values", {{0.0}, {1.0}}}}});
  std::ofstream(d / "study.json") << StudyJson("cat", 4, 24, grid, json::array(), {}).dump(2);
  return d;
}

TEST(StudyFigures, CategoricalGridKeysAreDrawnByNameOneTickEach) {
  const TempDir d = CategoricalStudy();
  const StudyFolderData s = LoadStudyFolderData(d);
  ASSERT_EQ(s.grid.size(), 2u);
  EXPECT_TRUE(s.grid[0].categorical);
  const auto figs = BuildStudyFigures(s);
  const Figure& kind = Find(figs, "by_controller.kind");
  ASSERT_EQ(kind.panels.size(), 4u);  // converged, t_converged, smallest separation, below the span
  for (const Panel& p : kind.panels) EXPECT_EQ(p.x_ticks, (std::vector<std::string>{"sng", "pd_slot", "consensus"}));
  // The points sit at the places 0, 1, 2, and both panels span one unit per
  // category, the empty median panel too.
  EXPECT_EQ(kind.panels[0].series[0].x, (std::vector<double>{0, 1, 2}));
  for (const PanelRanges& r : ComputeRanges(kind)) {
    EXPECT_DOUBLE_EQ(r.x.lo, -0.5);
    EXPECT_DOUBLE_EQ(r.x.hi, 2.5);
  }
  const Figure& safety = Find(figs, "by_safety.enabled");
  EXPECT_EQ(safety.panels[1].x_ticks, (std::vector<std::string>{"false", "true"}));
  // Nothing converged: the median panel says so.
  EXPECT_TRUE(kind.panels[1].series[0].x.empty());
  EXPECT_EQ(kind.panels[1].note, "no variant converged");
  EXPECT_EQ(kind.panels[0].note, "");
  // The report names the values too.
  WriteStudyReport(s, {});
  const std::string md = Slurp(d / "report.md");
  EXPECT_NE(md.find("| controller.kind | grid: sng, pd_slot, consensus |"), std::string::npos) << md;
  EXPECT_NE(md.find("| safety.enabled | grid: false, true |"), std::string::npos) << md;
}

TEST(StudyFigures, NumericGridKeysKeepNumbersAndAMedianPanelWithPointsHasNoNote) {
  const TempDir d = GridStudy();
  const StudyFolderData s = LoadStudyFolderData(d);
  EXPECT_FALSE(s.grid[0].categorical);
  const Figure& f = Find(BuildStudyFigures(s), "by_limiter.dv_max_mps");
  for (const Panel& p : f.panels) {
    EXPECT_TRUE(p.x_ticks.empty());
    EXPECT_EQ(p.note, "");
  }
  WriteStudyReport(s, {});
  EXPECT_NE(Slurp(d / "report.md").find("| limiter.dv_max_mps | grid: 2, 3, 5 |"), std::string::npos);
}

// --- The report ------------------------------------------------------------

TEST(StudyReport, ListsAreTheSlowestFastestAndClosestWithTheirCommands) {
  const TempDir d = GridStudy();
  const StudyFolderData s = LoadStudyFolderData(d);
  const Csv csv = ReadCsv(d / "results.csv");
  // Worst: stopped early, then never converged (each by w_final_max, the
  // largest first), then the latest; ties by index.
  std::vector<const Row*> ran;
  for (const Row& r : csv.rows) {
    if (r.ran()) ran.push_back(&r);
  }
  auto rank = [](const Row* r) {
    const int cls = r->f.at("status") != "completed" ? 0 : (!r->converged() ? 1 : 2);
    return std::make_tuple(cls, r->converged() ? -r->num("t_converged_s") : -r->num("w_final_max_m2"), r->index);
  };
  std::vector<const Row*> worst = ran, best, closest = ran;
  std::sort(worst.begin(), worst.end(), [&](auto* a, auto* b) { return rank(a) < rank(b); });
  for (const Row* r : ran) {
    if (r->f.at("status") == "completed" && r->converged()) best.push_back(r);
  }
  std::sort(best.begin(), best.end(), [](auto* a, auto* b) {
    return std::make_pair(a->num("t_converged_s"), a->index) < std::make_pair(b->num("t_converged_s"), b->index);
  });
  std::sort(closest.begin(), closest.end(), [](auto* a, auto* b) {
    return std::make_pair(a->num("min_separation_m"), a->index) < std::make_pair(b->num("min_separation_m"), b->index);
  });
  const StudyLists l = ReportLists(s.table);
  auto indices = [](const auto& v, size_t n) {
    std::vector<long> o;
    for (size_t k = 0; k < v.size() && k < n; ++k) o.push_back(v[k]->index);
    return o;
  };
  EXPECT_EQ(indices(l.worst, 9), indices(worst, kReportListed));
  EXPECT_EQ(indices(l.best, 9), indices(best, kReportListed));
  EXPECT_EQ(indices(l.closest, 9), indices(closest, kReportListed));
  // Kept (with a run folder): render it; otherwise make its scene and run it.
  EXPECT_EQ(RenderCommand(s, 31), "uavform render " + (d / "runs" / "31").string());
  EXPECT_EQ(RenderCommand(s, 40), "uavform study scene " + d.string() + " 40 --out v40.toml && uavform run v40.toml")
      << "kept but its run folder is missing";
  EXPECT_EQ(RenderCommand(s, 7), "uavform study scene " + d.string() + " 7 --out v7.toml && uavform run v7.toml");
  // The report lists them in that order, with their commands.
  WriteStudyReport(s, {});
  const std::string md = Slurp(d / "report.md");
  const size_t at = md.find("## Slowest or failed variants");
  ASSERT_NE(at, std::string::npos);
  size_t pos = at;
  for (const Row* r : std::vector<const Row*>(worst.begin(), worst.begin() + kReportListed)) {
    const size_t p = md.find("\n| " + std::to_string(r->index) + " | ", pos);
    ASSERT_NE(p, std::string::npos) << r->index;
    // The row shows how far the variant ended: its w_final_max, to 3 digits.
    char w[32];
    std::snprintf(w, sizeof w, " | %.3g | ", r->num("w_final_max_m2"));
    EXPECT_NE(md.substr(p, md.find('\n', p + 1) - p).find(w), std::string::npos) << r->index << " lacks" << w;
    pos = p + 1;
  }
  EXPECT_LT(pos, md.find("## Fastest variants"));
  EXPECT_NE(md.find("`uavform render " + (d / "runs" / "31").string() + "`"), std::string::npos);
  // Grid point dv = 3, ws = 1 (variants 24-31): 8 ran, 26 and 31 did not converge.
  EXPECT_NE(md.find("\n| 3 | 1 | 8 | 6 | "), std::string::npos) << md;
}

// A real study through study/, then its figures and report.
class RealStudy : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>("real");
    std::ofstream(*dir_ / "tiny.toml") << R"(name = "tiny"
[simulation]
t_end_s = 5.0
[flight]
cruise_velocity_mps = [30.45, 0.0, 0.0]
relative_origin_m = [0.0, 0.0, 0.0]
[game]
weight_scale = 0.1
converged_w_m2 = 60.0
[limiter]
dv_max_mps = 3.0
[formation]
slots_m = [[-20.0, 20.0, 0.0], [-20.0, -20.0, 0.0]]
[[uav]]
id = "a"
position_m = [0.0, 0.0, 500.0]
[[uav]]
id = "b"
position_m = [-10.0, 5.0, 500.0]
[[uav]]
id = "c"
position_m = [-15.0, -25.0, 505.0]
)";
    std::ofstream(*dir_ / "s.toml") << "name = \"real\"\nbase = \"tiny.toml\"\nsamples = 50\nseed = 4\nkeep = 1\n[grid]\n"
                                       "\"limiter.dv_max_mps\" = [2.0, 4.0]\n\"game.weight_scale\" = [0.05, 0.5]\n[random]\n"
                                       "\"uav.position_m\" = { jitter_normal_m = [6.0, 6.0, 2.0] }\n";
    study::StudyRunOptions o;
    o.out_dir = *dir_ / "out";
    o.jobs = 2;
    study::RunStudy(study::LoadStudyFile(*dir_ / "s.toml"), o);
    PlotOptions small;
    small.png_width = 900;
    small.png_height = 600;
    report_ = new StudyFiguresReport(WriteStudyFigures(*dir_ / "out", {Format::kPng, Format::kSvg}, small));
  }
  static void TearDownTestSuite() {
    dir_.reset();
    delete report_;
  }
  static std::unique_ptr<TempDir> dir_;
  static StudyFiguresReport* report_;
};
std::unique_ptr<TempDir> RealStudy::dir_;
StudyFiguresReport* RealStudy::report_ = nullptr;

TEST_F(RealStudy, FigureFilesAreValidAndNotBlank) {
  std::set<std::string> stems;
  int png = 0, svg = 0;
  for (const fs::path& f : report_->files) {
    if (f.extension() == ".png") {
      ++png;
      stems.insert(f.stem().string());
      const image::RgbImage img = image::ReadPng(f);
      ASSERT_EQ(img.width, 900) << f;
      // A by_ figure with the separation panels is 1.5 times as tall: four panels.
      const bool four_panels = f.stem().string().rfind("by_", 0) == 0 && img.height != 600;
      ASSERT_EQ(img.height, four_panels ? 900 : 600) << f;
      size_t dark = 0, edge = 0;
      const int mx = img.width / 100, my = img.height / 100;
      for (int y = 0; y < img.height; ++y) {
        for (int x = 0; x < img.width; ++x) {
          const bool d = img.rgb[(static_cast<size_t>(y) * img.width + x) * 3] < 128;
          dark += d;
          edge += d && (x < mx || x >= img.width - mx || y < my || y >= img.height - my);
        }
      }
      EXPECT_GT(dark, 2000u) << f << " looks blank";
      EXPECT_EQ(edge, 0u) << f << " has ink at its edge (a title or legend off the page)";
    } else if (f.extension() == ".svg") {
      ++svg;
      const std::string text = Slurp(f);
      EXPECT_NE(text.find("<svg"), std::string::npos) << f;
      EXPECT_GT(text.size(), 5000u) << f;
    }
  }
  EXPECT_EQ(png, svg);
  for (const char* name : {"t_converged_ecdf", "t_converged_hist", "min_separation_hist", "min_separation_vs_t_converged",
                           "by_limiter.dv_max_mps", "by_game.weight_scale", "heat_t_converged_game.weight_scale_x_limiter.dv_max_mps",
                           "heat_saturation_game.weight_scale_x_limiter.dv_max_mps",
                           "heat_min_separation_game.weight_scale_x_limiter.dv_max_mps", "by_uav_a.position_m_0"}) {
    EXPECT_TRUE(stems.count(name)) << name;
  }
  const std::string html = Slurp(*dir_ / "out" / "report.html");
  EXPECT_NE(html.find("<img src=\"figures/t_converged_ecdf.png\""), std::string::npos);
  EXPECT_EQ(html.find("http"), std::string::npos) << "the report must be self-contained";
  EXPECT_EQ(html.find("src=\"/"), std::string::npos) << "images are referenced relatively";
}

TEST_F(RealStudy, ReportNumbersAreStudyJsonsAndAgreeWithARecomputation) {
  const json j = json::parse(Slurp(*dir_ / "out" / "study.json"));
  const json& a = j["aggregates"];
  const Csv csv = ReadCsv(*dir_ / "out" / "results.csv");
  // study.json against results.csv, recomputed here.
  long ran = 0, conv = 0, below = 0;
  std::vector<double> t, sep;
  for (const Row& r : csv.rows) {
    if (!r.ran()) continue;
    ++ran;
    if (r.converged()) ++conv, t.push_back(r.num("t_converged_s"));
    sep.push_back(r.num("min_separation_m"));
    below += r.num("min_separation_m") < a["wing_span_m"].get<double>();
  }
  ASSERT_GT(conv, 10);
  ASSERT_LT(conv, ran) << "the test wants some variants that did not converge";
  EXPECT_EQ(a["ran"].get<long>(), ran);
  EXPECT_EQ(a["converged"].get<long>(), conv);
  EXPECT_EQ(a["below_wing_span"].get<long>(), below);
  const auto [lo, hi] = Wilson(conv, ran);
  EXPECT_NEAR(a["share_converged_wilson95"][0].get<double>(), lo, 1e-12);
  EXPECT_NEAR(a["share_converged_wilson95"][1].get<double>(), hi, 1e-12);
  EXPECT_NEAR(a["t_converged_s"]["p50"].get<double>(), Percentile(t, 0.5), 1e-12);
  EXPECT_NEAR(a["min_separation_m"]["p05"].get<double>(), Percentile(sep, 0.05), 1e-12);
  // The report prints study.json's numbers.
  const std::string md = Slurp(*dir_ / "out" / "report.md");
  auto pct = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f %%", 100 * v);
    return std::string(b);
  };
  auto f2 = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return std::string(b);
  };
  const std::string converged_row = "| converged | " + std::to_string(conv) + " of the " + std::to_string(ran) + " that ran: " +
                                    pct(a["share_converged"].get<double>()) + " (Wilson 95 %: " + pct(lo) + " to " + pct(hi) + ") |";
  EXPECT_NE(md.find(converged_row), std::string::npos) << converged_row << "\n" << md;
  const json& tq = a["t_converged_s"];
  const std::string t_row = "| t_converged (s), over the " + std::to_string(conv) + " converged | 5 %: " + f2(tq["p05"]) + ", 25 %: " +
                            f2(tq["p25"]) + ", median " + f2(tq["p50"]) + ", 75 %: " + f2(tq["p75"]) + ", 95 %: " + f2(tq["p95"]) + " |";
  EXPECT_NE(md.find(t_row), std::string::npos) << t_row;
  const json& sq = a["min_separation_m"];
  EXPECT_NE(md.find("| minimum separation (m), over the " + std::to_string(ran) + " that ran | 5 %: " + f2(sq["p05"])), std::string::npos);
  EXPECT_NE(md.find("| below the wing span (" + f2(a["wing_span_m"]) + " m) | " + std::to_string(below) + " of " + std::to_string(ran) + " |"),
            std::string::npos);
  EXPECT_NE(md.find("| variants | 200 ("), std::string::npos);
  // Every figure is in the report; kept variants are rendered from their run folders.
  for (const fs::path& f : report_->files) {
    if (f.extension() == ".png") {
      EXPECT_NE(md.find("](figures/" + f.filename().string() + ")"), std::string::npos) << f;
    }
  }
  for (long k : j["kept"].get<std::vector<long>>()) {
    EXPECT_NE(md.find("`uavform render " + (*dir_ / "out" / "runs" / std::to_string(k)).string() + "`"), std::string::npos) << k;
  }
}

// One grid point is singular ("1 grid point").
TEST(StudyReport, OneGridPointIsSingular) {
  const TempDir d = RandomStudy();
  WriteStudyReport(LoadStudyFolderData(d), {});
  const std::string md = Slurp(d / "report.md");
  EXPECT_NE(md.find("; 120 variants (1 grid point × 120 samples), seed 9."), std::string::npos) << md.substr(0, 400);
  const TempDir g = GridStudy();
  WriteStudyReport(LoadStudyFolderData(g), {});
  EXPECT_NE(Slurp(g / "report.md").find("; 48 variants (6 grid points × 8 samples), seed 9."), std::string::npos);
}

// A study whose every variant made an invalid scene says that none ran and
// lists the invalid ones with their reason (not "0 of the 0 that ran").
TEST(StudyReport, AStudyWhereNoVariantRanSaysSoAndListsTheInvalidOnes) {
  const TempDir d("none_ran");
  study::ResultsTable t;
  t.varied_columns = {"airframe.cd0"};
  for (long i = 0; i < 7; ++i) {
    study::VariantRow r;
    r.index = i;
    r.varied = {2.0 + i};
    r.status = "invalid";
    r.message = "airframe.cd0: must be in [0, 1], got " + std::to_string(2 + i);
    t.rows.push_back(r);
  }
  study::WriteResults(d / "results.csv", t);
  const json random = json::array({{{"key", {{"key", "airframe.cd0"}, {"kind", "number"}, {"per_uav", false}}},
                                    {"distribution", "normal"}, {"params", {0.5, 1000.0}}}});
  json j = StudyJson("none", 7, 7, json::array(), random, {});
  j["aggregates"]["share_converged"] = 0.0;
  j["aggregates"]["share_converged_wilson95"] = {0.0, 1.0};
  j["aggregates"]["statuses"] = {{"invalid", 7}};
  std::ofstream(d / "study.json") << j.dump(2);
  WriteStudyReport(LoadStudyFolderData(d), {});
  const std::string md = Slurp(d / "report.md");
  EXPECT_NE(md.find("| converged | n/a: no variant ran |"), std::string::npos) << md;
  EXPECT_NE(md.find("| below the wing span (3.66 m) | n/a: no variant ran |"), std::string::npos) << md;
  EXPECT_EQ(md.find("0 of the 0"), std::string::npos) << md;
  // Nothing to plot: the Figures section says so, as the other empty ones do.
  EXPECT_NE(md.find("## Figures\n\nNone.\n\n## "), std::string::npos) << md;
  EXPECT_NE(Slurp(d / "report.html").find("<h2>Figures</h2>\n<p>None.</p>\n<h2>"), std::string::npos);
  const size_t at = md.find("## Invalid variants");
  ASSERT_NE(at, std::string::npos) << md;
  const std::string section = md.substr(at);
  // The first kReportListed by index, each with the scene reader's reason.
  for (long i = 0; i < 7; ++i) {
    const bool listed = i < kReportListed;
    EXPECT_EQ(section.find("| " + std::to_string(i) + " | invalid (airframe.cd0: must be in [0, 1], got " + std::to_string(2 + i) + ") | - |") !=
                  std::string::npos,
              listed)
        << i << "\n" << section;
  }
}

TEST(StudyFigures, AFolderThatIsNotMergedSaysSo) {
  const TempDir d("unmerged");
  try {
    LoadStudyFolderData(d);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), d.string() + ": no study.json (the study is not merged yet: `uavform study merge " + d.string() + "`)");
  }
}

// Above kMaxScatterPoints, the scatter of separation against time becomes a
// density: each cell's count, recounted here by hand, sits in the series of
// its decade; and the ECDF keeps at most about kMaxScatterPoints steps, each
// still at the share of the variants converged by then.
TEST(StudyFigures, ABigStudyDrawsDensitiesNotOnePointPerVariant) {
  const TempDir d("dense");
  study::ResultsTable t;
  t.varied_columns = {"game.weight_scale"};
  const long n = kMaxScatterPoints + 3000;
  for (long i = 0; i < n; ++i) {
    study::VariantRow r = MakeRow(i, {std::fmod(i * 0.6180339887498949, 1.0)});
    r.status = "completed";
    r.message.clear();
    r.converged = true;
    r.t_converged_s = 10.0 + std::fmod(i * 0.7548776662466927, 1.0) * 40.0;
    r.min_separation_m = 1.0 + std::pow(std::fmod(i * 0.5698402909980532, 1.0), 3) * 20.0;  // crowded low: several decades
    t.rows.push_back(r);
  }
  study::WriteResults(d / "results.csv", t);
  const json random = json::array({{{"key", {{"key", "game.weight_scale"}, {"kind", "number"}, {"per_uav", false}}},
                                    {"distribution", "uniform"}, {"params", {0.0, 1.0}}}});
  std::ofstream(d / "study.json") << StudyJson("dense", n, n, json::array(), random, {}).dump(2);
  const StudyFolderData s = LoadStudyFolderData(d);
  const auto figs = BuildStudyFigures(s);
  const Figure& f = Find(figs, "min_separation_vs_t_converged");
  const auto& series = f.panels.at(0).series;
  ASSERT_GE(series.size(), 2u);
  EXPECT_TRUE(f.legend);
  // Hand count of the cells.
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const auto& r : t.rows) {
    x0 = std::min(x0, *r.t_converged_s), x1 = std::max(x1, *r.t_converged_s);
    y0 = std::min(y0, *r.min_separation_m), y1 = std::max(y1, *r.min_separation_m);
  }
  const double wx = (x1 - x0) / kDensityCellsX, wy = (y1 - y0) / kDensityCellsY;
  std::map<std::pair<int, int>, long> count;
  for (const auto& r : t.rows) {
    const int i = std::min(kDensityCellsX - 1, static_cast<int>((*r.t_converged_s - x0) / wx));
    const int j = std::min(kDensityCellsY - 1, static_cast<int>((*r.min_separation_m - y0) / wy));
    ++count[{i, j}];
  }
  size_t drawn = 0;
  for (size_t k = 0; k < series.size(); ++k) {
    const long lo = std::stol(series[k].label);  // "10-99 per cell"
    EXPECT_EQ(series[k].label, (lo == 1 ? "1-9" : std::to_string(lo) + "-" + std::to_string(10 * lo - 1)) + " per cell");
    EXPECT_FALSE(series[k].x.empty());
    for (size_t p = 0; p < series[k].x.size(); ++p) {
      const int i = static_cast<int>(std::floor((series[k].x[p] - x0) / wx));
      const int j = static_cast<int>(std::floor((series[k].y[p] - y0) / wy));
      const long c = count.at({i, j});
      EXPECT_TRUE(c >= lo && c < 10 * lo) << "cell " << i << "," << j << " holds " << c << ", drawn in the series from " << lo;
      ++drawn;
    }
  }
  EXPECT_EQ(drawn, count.size());  // every cell with a variant, once
  // The ECDF: fewer steps than variants, each at the share converged by its time.
  const Figure& e = Find(figs, "t_converged_ecdf");
  const Series& st = e.panels.at(0).series.at(0);
  EXPECT_LE(st.x.size(), static_cast<size_t>(kMaxScatterPoints) + 2);
  std::vector<double> tc;
  for (const auto& r : t.rows) tc.push_back(*r.t_converged_s);
  std::sort(tc.begin(), tc.end());
  for (size_t p = 1; p < st.x.size(); ++p) {
    const double by = 100.0 * static_cast<double>(std::upper_bound(tc.begin(), tc.end(), st.x[p]) - tc.begin()) / static_cast<double>(n);
    EXPECT_NEAR(st.y[p], by, 1e-9) << st.x[p];
  }
  EXPECT_EQ(st.x.back(), tc.back());
  EXPECT_DOUBLE_EQ(st.y.back(), 100.0);
}

// Figures are drawn into a staging folder: a merge interrupted while it
// draws them leaves the earlier merge's figures and report as they were.
TEST(StudyFigures, AnInterruptionWhileDrawingLeavesTheEarlierFigures) {
  const TempDir d = RandomStudy();
  WriteStudyFigures(d);
  std::map<std::string, std::string> before;
  for (const auto& e : fs::directory_iterator(d / "figures")) before[e.path().filename().string()] = Slurp(e.path());
  ASSERT_FALSE(before.empty());
  const std::string report = Slurp(d / "report.md");
  io::SimulateInterruptForTesting(SIGINT);
  EXPECT_THROW(WriteStudyFigures(d), io::Interrupted);
  io::SimulateInterruptForTesting(0);
  std::map<std::string, std::string> after;
  for (const auto& e : fs::directory_iterator(d / "figures")) after[e.path().filename().string()] = Slurp(e.path());
  EXPECT_EQ(after, before);
  EXPECT_EQ(Slurp(d / "report.md"), report);
  for (const auto& e : fs::directory_iterator(d)) {
    EXPECT_EQ(e.path().filename().string().find(".uavform-"), std::string::npos) << "left behind: " << e.path();
  }
}

}  // namespace
}  // namespace uavform::figures
