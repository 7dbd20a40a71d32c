#include "figures/study_report.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <sstream>
#include <stdexcept>

#include "figures/report_text.hpp"
#include "io/atomic_write.hpp"
#include "stats/statistics.hpp"
#include "study/rankings.hpp"

namespace uavform::figures {

namespace fs = std::filesystem;
using detail::Fmt;
using detail::Html;
using nlohmann::json;

namespace {

// Most grid points listed in the report's table of grid points.
constexpr size_t kMaxGridRows = 200;
// Most varied values shown beside each listed variant.
constexpr size_t kMaxVariedShown = 4;

// A table written both as Markdown and as HTML.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string Markdown() const {
    std::string o = "|";
    for (const auto& h : header) o += " " + h + " |";
    o += "\n|";
    for (size_t i = 0; i < header.size(); ++i) o += "---|";
    o += "\n";
    for (const auto& r : rows) {
      o += "|";
      for (const auto& c : r) o += " " + c + " |";
      o += "\n";
    }
    return o + "\n";
  }
  std::string HtmlText() const {
    std::string o = "<table><tr>";
    for (const auto& h : header) o += "<th>" + Html(h) + "</th>";
    o += "</tr>\n";
    for (const auto& r : rows) {
      o += "<tr>";
      for (const auto& c : r) o += "<td>" + Html(c) + "</td>";
      o += "</tr>\n";
    }
    return o + "</table>\n";
  }
};

std::string G(double v) { return Fmt("%g", v); }
std::string Pct(double share) { return Fmt("%.1f", 100 * share) + " %"; }

std::string ListOf(const json& a, const std::string& unit = "") {
  std::string o;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].is_array() && a[i].size() == 1) {
      o += (i ? ", " : "") + G(a[i][0].get<double>());
    } else if (a[i].is_array()) {
      o += (i ? ", " : "") + std::string("[") + ListOf(a[i]) + "]";
    } else {
      o += (i ? ", " : "") + G(a[i].get<double>());
    }
  }
  return o + unit;
}

std::string Joined(const std::vector<std::string>& names) {
  std::string o;
  for (const auto& n : names) o += (o.empty() ? "" : ", ") + n;
  return o;
}

// What was varied, one row per key, from study.json's resolved study.
Table VariedTable(const json& st) {
  Table t{{"key", "varied as"}, {}};
  for (const json& g : st["grid"]) {
    // A string or boolean key by its names, not by the places its column holds.
    const std::string values = g.contains("labels") ? Joined(g["labels"].get<std::vector<std::string>>()) : ListOf(g["values"]);
    t.rows.push_back({g["key"]["key"].get<std::string>(), "grid: " + values});
  }
  for (const json& r : st["random"]) {
    const std::string d = r["distribution"].get<std::string>();
    std::string how = d + " [" + ListOf(r["params"]) + "]";
    if (d == "jitter_normal_m") how = "added normal jitter, sd [" + ListOf(r["params"]) + "]";
    if (d == "jitter_uniform_m") how = "added uniform jitter, half-width [" + ListOf(r["params"]) + "]";
    if (r["key"].value("per_uav", false)) how += ", each UAV independently";
    t.rows.push_back({r["key"]["key"].get<std::string>(), "random: " + how});
  }
  if (st.contains("cloud") && st["cloud"].is_object()) {
    const json& c = st["cloud"];
    const long lo = c["n_uav"][0].get<long>(), hi = c["n_uav"][1].get<long>();
    t.rows.push_back({"cloud", "generated formations: " + (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi) + " (uniform)") +
                                   " UAVs in a [" + ListOf(c["box_m"]) + "] m box, at least " + G(c["min_spacing_m"].get<double>()) +
                                   " m apart, into a grid of slots " + G(c["slot_spacing_m"].get<double>()) + " m apart; c, d scaled so that N c d <= " +
                                   G(c["max_cd_product"].get<double>())});
  }
  return t;
}

std::string QuantileText(const json& q, const char* f) {
  if (q.is_null()) return "none";
  return "5 %: " + Fmt(f, q["p05"].get<double>()) + ", 25 %: " + Fmt(f, q["p25"].get<double>()) + ", median " +
         Fmt(f, q["p50"].get<double>()) + ", 75 %: " + Fmt(f, q["p75"].get<double>()) + ", 95 %: " + Fmt(f, q["p95"].get<double>());
}

// The aggregates of study.json, as people read them.
Table AggregatesTable(const json& a) {
  Table t{{"quantity", "value"}, {}};
  std::string statuses;
  for (auto it = a["statuses"].begin(); it != a["statuses"].end(); ++it) {
    statuses += (statuses.empty() ? "" : ", ") + std::to_string(it.value().get<long>()) + " " + it.key();
  }
  t.rows.push_back({"variants", std::to_string(a["variants"].get<long>()) + " (" + statuses + ")"});
  const long ran = a["ran"].get<long>(), conv = a["converged"].get<long>();
  if (ran == 0) {
    // No share of nothing: every variant made an invalid scene (their statuses above).
    t.rows.push_back({"converged", "n/a: no variant ran"});
  } else {
    t.rows.push_back({"converged", std::to_string(conv) + " of the " + std::to_string(ran) + " that ran: " + Pct(a["share_converged"].get<double>()) +
                                       " (Wilson 95 %: " + Pct(a["share_converged_wilson95"][0].get<double>()) + " to " +
                                       Pct(a["share_converged_wilson95"][1].get<double>()) + ")"});
  }
  const json& tq = a["t_converged_s"];
  t.rows.push_back({"t_converged (s)" + (tq.is_null() ? std::string() : ", over the " + std::to_string(tq["n"].get<long>()) + " converged"),
                    QuantileText(tq, "%.2f")});
  const json& sq = a["min_separation_m"];
  t.rows.push_back({"minimum separation (m)" + (sq.is_null() ? std::string() : ", over the " + std::to_string(sq["n"].get<long>()) + " that ran"),
                    QuantileText(sq, "%.2f")});
  t.rows.push_back({"below the wing span (" + Fmt("%.2f", a["wing_span_m"].get<double>()) + " m)",
                    ran == 0 ? std::string("n/a: no variant ran") : std::to_string(a["below_wing_span"].get<long>()) + " of " + std::to_string(ran)});
  if (ran > 0 && a.contains("started_within_wing_span")) {
    const long within = a["started_within_wing_span"].get<long>(), outside = a["below_wing_span_from_outside"].get<long>();
    t.rows.push_back({"started closer than the wing span", std::to_string(within) + " of " + std::to_string(ran)});
    t.rows.push_back({"below the wing span from a start outside it",
                      std::to_string(outside) + " of the " + std::to_string(ran - within) + " that started outside it"});
  }
  return t;
}

// One row per grid point: its values and what its variants did.
Table GridTable(const StudyFolderData& s, size_t* shown, size_t* points) {
  Table t;
  for (const auto& g : s.grid) t.header.push_back(g.axis_label);
  for (const char* h : {"ran", "converged", "median t_converged (s)", "median input saturation (%)", "smallest separation (m)", "below wing span"}) {
    t.header.push_back(h);
  }
  struct Point {
    long ran = 0, conv = 0, below = 0;
    std::vector<double> tc, sat;
    std::optional<double> sep;
  };
  size_t n = 1;
  for (const auto& g : s.grid) n *= g.labels.size();
  *points = n;
  std::vector<Point> pts(std::min(n, kMaxGridRows));
  for (const auto& r : s.table.rows) {
    const size_t g = static_cast<size_t>(r.index / std::max(1L, s.samples));
    if (g >= pts.size() || r.status == "invalid") continue;
    Point& p = pts[g];
    ++p.ran;
    if (r.converged && r.t_converged_s) ++p.conv, p.tc.push_back(*r.t_converged_s);
    if (r.input_saturation_fraction) p.sat.push_back(100 * *r.input_saturation_fraction);
    if (r.min_separation_m) {
      p.sep = std::min(p.sep.value_or(*r.min_separation_m), *r.min_separation_m);
      p.below += *r.min_separation_m < s.wing_span_m;
    }
  }
  auto median = [](std::vector<double> v, const char* f) {
    if (v.empty()) return std::string("-");
    std::sort(v.begin(), v.end());
    return Fmt(f, stats::Quantile(v, 0.5));
  };
  for (size_t g = 0; g < pts.size(); ++g) {
    std::vector<std::string> row;
    const std::vector<size_t> idx = GridValueIndices(s, static_cast<long>(g) * s.samples);
    for (size_t k = 0; k < s.grid.size(); ++k) row.push_back(s.grid[k].labels[idx[k]]);
    const Point& p = pts[g];
    row.push_back(std::to_string(p.ran));
    row.push_back(std::to_string(p.conv));
    row.push_back(median(p.tc, "%.2f"));
    row.push_back(median(p.sat, "%.1f"));
    row.push_back(p.sep ? Fmt("%.2f", *p.sep) : "-");
    row.push_back(std::to_string(p.below));
    t.rows.push_back(row);
  }
  *shown = pts.size();
  return t;
}

// Pairs of variants that differ in safety.enabled alone (the same draw and
// the same other grid values, in a study with common draws): what the
// filter changed, for each combination of the other grid keys.
std::optional<Table> FilterCostTable(const StudyFolderData& s) {
  size_t axis = s.grid.size();
  for (size_t k = 0; k < s.grid.size(); ++k) {
    if (s.grid[k].key == "safety.enabled") axis = k;
  }
  if (axis == s.grid.size() || !s.common_draws) return std::nullopt;
  const auto& labels = s.grid[axis].labels;
  const auto off = std::find(labels.begin(), labels.end(), "false"), on = std::find(labels.begin(), labels.end(), "true");
  if (off == labels.end() || on == labels.end()) return std::nullopt;
  // results.csv is sorted by index: a variant is found by bisection.
  const auto& rows = s.table.rows;
  auto find = [&rows](long index) -> const StudyRow* {
    const auto it = std::lower_bound(rows.begin(), rows.end(), index, [](const StudyRow& r, long i) { return r.index < i; });
    return it != rows.end() && it->index == index ? &*it : nullptr;
  };
  struct Cell {
    long pairs = 0, conv_off = 0, conv_on = 0, below_off = 0, below_on = 0, below_on_from_outside = 0;
    std::vector<double> dt;
  };
  std::map<std::string, Cell> cells;
  for (const auto& r : s.table.rows) {
    std::vector<size_t> idx = GridValueIndices(s, r.index);
    if (labels[idx[axis]] != "false" || r.status == "invalid") continue;
    // The partner's grid point: the same values but safety.enabled = true.
    idx[axis] = static_cast<size_t>(on - labels.begin());
    long g = 0;
    for (size_t k = 0; k < s.grid.size(); ++k) g = g * static_cast<long>(s.grid[k].labels.size()) + static_cast<long>(idx[k]);
    const StudyRow* partner = find(g * s.samples + r.index % s.samples);
    if (!partner || partner->status == "invalid") continue;
    const StudyRow& q = *partner;
    std::string other;
    for (size_t k = 0; k < s.grid.size(); ++k) {
      if (k != axis) other += (other.empty() ? "" : ", ") + s.grid[k].labels[idx[k]];
    }
    Cell& c = cells[other.empty() ? "all" : other];
    ++c.pairs;
    c.conv_off += r.converged;
    c.conv_on += q.converged;
    if (r.converged && q.converged) c.dt.push_back(*q.t_converged_s - *r.t_converged_s);
    c.below_off += r.min_separation_m && *r.min_separation_m < s.wing_span_m;
    const bool below_on = q.min_separation_m && *q.min_separation_m < s.wing_span_m;
    c.below_on += below_on;
    c.below_on_from_outside += below_on && !(q.start_separation_m && *q.start_separation_m < s.wing_span_m);
  }
  Table t{{"other grid values", "pairs", "converged off / on", "below span off / on (on, from outside it)",
           "convergence time cost (s): median, 95 %"},
          {}};
  for (auto& [name, c] : cells) {
    std::sort(c.dt.begin(), c.dt.end());
    const std::string cost = c.dt.empty() ? "-" : Fmt("%+.2f", stats::Quantile(c.dt, 0.5)) + ", " + Fmt("%+.2f", stats::Quantile(c.dt, 0.95));
    t.rows.push_back({name, std::to_string(c.pairs), std::to_string(c.conv_off) + " / " + std::to_string(c.conv_on),
                      std::to_string(c.below_off) + " / " + std::to_string(c.below_on) + " (" + std::to_string(c.below_on_from_outside) + ")",
                      cost});
  }
  return t;
}

Table VariantTable(const StudyFolderData& s, const std::vector<const StudyRow*>& rows) {
  Table t{{"variant", "status", "t_converged (s)", "w_final max (m²)", "min separation (m)", "input saturation (%)"}, {}};
  // The grid values, and the other varied values when there are few.
  size_t others = 0;
  for (const auto& c : s.columns) others += !c.grid;
  const bool show_varied = !s.grid.empty() || (others > 0 && others <= kMaxVariedShown);
  if (show_varied) t.header.push_back("varied");
  t.header.push_back("render it with");
  for (const StudyRow* r : rows) {
    std::vector<std::string> row = {std::to_string(r->index), std::string(r->status) + (r->message.empty() ? "" : " (" + r->message + ")"),
                                    r->t_converged_s ? Fmt("%.2f", *r->t_converged_s) : r->status == "invalid" ? "-" : "never",
                                    r->w_final_max_m2 ? Fmt("%.3g", *r->w_final_max_m2) : "-",
                                    r->min_separation_m ? Fmt("%.2f", *r->min_separation_m) : "-",
                                    r->input_saturation_fraction ? Fmt("%.1f", 100 * *r->input_saturation_fraction) : "-"};
    if (show_varied) {
      std::string v;
      const std::vector<size_t> idx = GridValueIndices(s, r->index);
      for (size_t k = 0; k < s.grid.size(); ++k) v += (v.empty() ? "" : ", ") + s.grid[k].axis_label + " = " + s.grid[k].labels[idx[k]];
      for (size_t c = 0; c < s.columns.size() && others <= kMaxVariedShown; ++c) {
        if (!s.columns[c].grid) v += (v.empty() ? "" : ", ") + s.columns[c].name + " = " + G(r->varied[c]);
      }
      row.push_back(v);
    }
    row.push_back(RenderCommand(s, r->index));
    t.rows.push_back(row);
  }
  return t;
}

// Markdown text with `code` spans as HTML.
std::string InlineHtml(const std::string& md) {
  std::string o;
  bool code = false;
  size_t start = 0;
  for (size_t i = 0; i <= md.size(); ++i) {
    if (i == md.size() || md[i] == '`') {
      o += Html(md.substr(start, i - start));
      if (i < md.size()) o += code ? "</code>" : "<code>";
      code = !code;
      start = i + 1;
    }
  }
  return o;
}

// Markdown cells cannot hold a '|' unescaped; commands hold "&&".
std::string MdCode(const std::string& s) { return "`" + s + "`"; }

}  // namespace

std::string RenderCommand(const StudyFolderData& s, long index) {
  const std::string dir = s.dir.string(), i = std::to_string(index);
  std::error_code ec;
  const bool kept = std::find(s.kept.begin(), s.kept.end(), index) != s.kept.end() &&
                    fs::is_regular_file(s.dir / "runs" / i / "trajectory.csv", ec);
  if (kept) return detail::ShellCommand({"uavform", "render", (s.dir / "runs" / i).string()});
  return detail::ShellCommand({"uavform", "study", "scene", dir, i, "--out", "v" + i + ".toml"}) + " && " +
         detail::ShellCommand({"uavform", "run", "v" + i + ".toml"});
}

StudyLists ReportLists(const StudyRows& t) {
  StudyLists l;
  l.worst = study::FirstRanked(t.rows, study::Ranking::kSlowest, kReportListed);
  l.best = study::FirstRanked(t.rows, study::Ranking::kFastest, kReportListed);
  l.closest = study::FirstRanked(t.rows, study::Ranking::kClosest, kReportListed);
  for (const auto& r : t.rows) {
    if (r.status == "invalid" && l.invalid.size() < kReportListed) l.invalid.push_back(&r);
  }
  return l;
}

namespace {

// A section of the report that lists variants (or pairs of them) in a table.
struct Section {
  std::string title, intro;
  Table table;
  bool last_column_is_a_command = true;
};

// The variants that started with two UAVs closer than the wing span: how
// many, and the first kReportListed by index.
Section StartsWithinWingSpanSection(const StudyFolderData& s) {
  std::vector<const StudyRow*> within;
  long within_count = 0;
  for (const auto& r : s.table.rows) {
    if (r.status == "invalid" || !r.start_separation_m || !(*r.start_separation_m < s.wing_span_m)) continue;
    ++within_count;
    if (within.size() < kReportListed) within.push_back(&r);
  }
  return {"Starts closer than the wing span",
          std::to_string(within_count) + " variants started with two UAVs closer than the " +
              Fmt("%.2f", s.wing_span_m) + " m wing span: their closest approach is at the start, whatever "
              "the controller does. The first " + std::to_string(kReportListed) + " by index.",
          VariantTable(s, within)};
}

// The report's sections of variants, in order: slowest or failed, fastest,
// closest approaches, starts within the wing span, what the safety filter
// cost (in a study that pairs its variants so) and the invalid variants (if any).
std::vector<Section> VariantSections(const StudyFolderData& s) {
  const StudyLists lists = ReportLists(s.table);
  std::vector<Section> sections = {
      {"Slowest or failed variants",
       "Stopped early first, then never converged (each by how far they ended: the largest w_final_max first), then the "
       "latest to converge.",
       VariantTable(s, lists.worst)},
      {"Fastest variants", "The earliest to converge.", VariantTable(s, lists.best)},
      {"Closest approaches", "The smallest distance between any two UAVs.", VariantTable(s, lists.closest)}};
  sections.push_back(StartsWithinWingSpanSection(s));
  if (const auto cost = FilterCostTable(s)) {
    sections.push_back({"What the safety filter cost",
                        "Pairs of variants with the same draw and grid values but safety.enabled: the convergence time with "
                        "the filter less without it, over the pairs where both converged.",
                        *cost, false});
  }
  if (!lists.invalid.empty()) {
    sections.push_back({"Invalid variants",
                        "Variants whose scene is not a valid scene (the reason is the scene reader's); they did not run. The first " +
                            std::to_string(kReportListed) + " by index (results.csv has them all).",
                        VariantTable(s, lists.invalid)});
  }
  return sections;
}

// The report's first line: the base scene, the variants and the seed (st: study.json's "study").
std::string Overview(const StudyFolderData& s, const json& st) {
  const long grid_n = st.value("grid_points", 1L);
  const std::string base = s.base_source == s.base + " (built-in)" ? "the built-in scene `" + s.base + "`" : "`" + s.base_source + "`";
  return "Base scene: " + base + "; " + std::to_string(s.variants) + " variants (" +
         std::to_string(grid_n) + (grid_n == 1 ? " grid point × " : " grid points × ") + std::to_string(s.samples) +
         (s.samples == 1 ? " sample), seed " : " samples), seed ") +
         std::to_string(s.seed) + ".";
}

// The commands that run the study again (when its file is known) and merge it.
std::vector<std::string> ReproduceCommands(const StudyFolderData& s) {
  std::vector<std::string> reproduce;
  if (!s.source.empty()) reproduce.push_back(detail::ShellCommand({"uavform", "study", s.source, "--out", s.dir.string()}));
  reproduce.push_back(detail::ShellCommand({"uavform", "study", "merge", s.dir.string()}) + "    # figures and this report again");
  return reproduce;
}

// Everything the report says, for its Markdown and its HTML form.
struct ReportContent {
  std::string overview;
  Table varied, aggregates, grid;
  std::string grid_note;  // when the grid table does not list every point
  std::vector<Section> sections;
  std::vector<std::string> reproduce;
};

ReportContent ComposeReport(const StudyFolderData& s) {
  const json j = json::parse(s.study_json);
  const json& st = j["study"];
  ReportContent c;
  c.varied = VariedTable(st);
  c.aggregates = AggregatesTable(j["aggregates"]);
  size_t grid_shown = 0, grid_points = 0;
  if (!s.grid.empty()) c.grid = GridTable(s, &grid_shown, &grid_points);
  c.sections = VariantSections(s);
  c.overview = Overview(s, st);
  c.reproduce = ReproduceCommands(s);
  if (grid_shown < grid_points) {
    c.grid_note = "The first " + std::to_string(grid_shown) + " of " + std::to_string(grid_points) +
                  " grid points; every variant is in results.csv.\n\n";
  }
  return c;
}

std::string ReportMarkdown(const StudyFolderData& s, const ReportContent& c,
                           const std::vector<std::string>& figure_files) {
  std::ostringstream md;
  md << "# uavform study report: " << s.name << "\n\n";
  if (!s.description.empty()) md << s.description << "\n\n";
  md << c.overview << " Results: `results.csv`; aggregates: `study.json`.\n\n";
  md << "## What was varied\n\n" << c.varied.Markdown();
  md << "## Aggregates\n\nFrom study.json. Shares are of the variants that ran (not invalid); quantiles are linear between order "
        "statistics (type 7).\n\n"
     << c.aggregates.Markdown();
  if (!s.grid.empty()) {
    md << "## Grid points\n\nOver the " << s.samples << " samples of each point.\n\n"
       << c.grid_note << c.grid.Markdown();
  }
  md << "## Figures\n\n";
  if (figure_files.empty()) md << "None.\n\n";
  for (const auto& f : figure_files) md << "![" << f << "](" << f << ")\n\n";
  for (const Section& sec : c.sections) {
    Table t = sec.table;
    for (auto& row : t.rows) {
      if (sec.last_column_is_a_command) row.back() = MdCode(row.back());
    }
    md << "## " << sec.title << "\n\n" << sec.intro << "\n\n" << (t.rows.empty() ? std::string("None.\n\n") : t.Markdown());
  }
  md << "## Reproduce\n\n```sh\n";
  for (const auto& r : c.reproduce) md << r << "\n";
  md << "```\n";
  return md.str();
}

std::string ReportHtml(const StudyFolderData& s, const ReportContent& c,
                       const std::vector<std::string>& figure_files) {
  std::ostringstream h;
  h << detail::HtmlHead("uavform study: " + s.name);
  h << "<h1>uavform study report: " << Html(s.name) << "</h1>\n";
  if (!s.description.empty()) h << "<p>" << Html(s.description) << "</p>\n";
  h << "<p>" << InlineHtml(c.overview)
    << " Results: <code>results.csv</code>; aggregates: <code>study.json</code>.</p>\n";
  h << "<h2>What was varied</h2>\n" << c.varied.HtmlText();
  h << "<h2>Aggregates</h2>\n<p>From study.json. Shares are of the variants that ran (not invalid); quantiles are linear between "
       "order statistics (type 7).</p>\n"
    << c.aggregates.HtmlText();
  if (!s.grid.empty()) {
    h << "<h2>Grid points</h2>\n<p>Over the " << s.samples << " samples of each point. "
      << Html(c.grid_note) << "</p>\n"
      << c.grid.HtmlText();
  }
  h << "<h2>Figures</h2>\n";
  if (figure_files.empty()) h << "<p>None.</p>\n";
  for (const auto& f : figure_files) h << "<img src=\"" << Html(f) << "\" alt=\"" << Html(f) << "\">\n";
  for (const Section& sec : c.sections) {
    h << "<h2>" << Html(sec.title) << "</h2>\n<p>" << Html(sec.intro) << "</p>\n" << (sec.table.rows.empty() ? "<p>None.</p>\n" : sec.table.HtmlText());
  }
  h << "<h2>Reproduce</h2>\n<pre>";
  for (const auto& r : c.reproduce) h << Html(r) << "\n";
  h << "</pre>\n</html>\n";
  return h.str();
}

}  // namespace

void WriteStudyReport(const StudyFolderData& s, const std::vector<std::string>& figure_files) {
  const ReportContent c = ComposeReport(s);
  io::WriteFileAtomic(s.dir / "report.md", ReportMarkdown(s, c, figure_files),
                      "WriteStudyReport()");
  io::WriteFileAtomic(s.dir / "report.html", ReportHtml(s, c, figure_files), "WriteStudyReport()");
}

StudyFiguresReport WriteStudyFigures(const fs::path& dir, const std::vector<Format>& formats, const PlotOptions& plot) {
  const auto t0 = std::chrono::steady_clock::now();
  const StudyFolderData s = LoadStudyFolderData(dir);
  const std::vector<Figure> figs = BuildStudyFigures(s);
  // Drawn into a staging folder that replaces figures/ (an earlier merge's,
  // the study's own folder) when every figure is there: an interruption
  // leaves the earlier figures whole.
  io::StagingFolder staging(dir / "figures", "WriteStudyFigures()");
  const fs::path fig_dir = staging.path();
  auto drawn = [&](Format f) { return std::find(formats.begin(), formats.end(), f) != formats.end(); };
  const std::string shown = drawn(Format::kPng) ? ".png" : (drawn(Format::kSvg) ? ".svg" : "");
  StudyFiguresReport rep;
  std::vector<std::string> rel;
  for (const Figure& f : figs) {
    for (const auto& p : PlotFigure(f, fig_dir, formats, plot)) {
      rep.files.push_back(dir / "figures" / p.filename());
      if (p.extension() == shown) rel.push_back("figures/" + p.filename().string());
    }
  }
  staging.Replace();
  WriteStudyReport(s, rel);
  rep.files.push_back(dir / "report.md");
  rep.files.push_back(dir / "report.html");
  rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace uavform::figures
