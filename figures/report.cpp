#include "figures/report.hpp"

#include "figures/report_text.hpp"
#include "io/atomic_write.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

namespace uavform::figures {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using detail::Fmt;
using detail::Html;
using detail::HtmlHead;
using detail::ShellCommand;

// The paper's printed values (Section 5 and Table 2).
constexpr double kPaperW0[3] = {323.02, 357.29, 1162.68};
constexpr double kPaperW40[3] = {0.682, 0.738, 0.762};
constexpr double kPaperTConverged = 33.54;
constexpr double kPaperTrimAlphaDeg = 7.681, kPaperTrimThrustN = 240.4;

std::string Vec3(const double* v, const char* f = "%.2f") {
  return "[" + Fmt(f, v[0]) + ", " + Fmt(f, v[1]) + ", " + Fmt(f, v[2]) + "]";
}

// A summary.json value for people: numbers as %g, arrays as [a, b, c],
// strings without quotes.
std::string SettingText(const json& v) {
  if (v.is_number()) return Fmt("%g", v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array()) {
    std::string o = "[";
    for (size_t i = 0; i < v.size(); ++i) o += (i ? ", " : "") + SettingText(v[i]);
    return o + "]";
  }
  return v.dump();
}

// The command that reproduces the run: the one recorded in summary.json, or
// (for runs made by older versions or other programs) `uavform run SCENE`.
std::string ReproduceCommand(const json& s) {
  if (s.contains("command") && !s["command"].empty()) return ShellCommand(s["command"].get<std::vector<std::string>>());
  const std::string source = s.value("scene_source", "");
  if (source.empty() || source.find("built-in") != std::string::npos) return "uavform run";
  return ShellCommand({"uavform", "run", source});
}

// summary.json of a run, parsed; `needs` says what for when it is missing.
// summary.json of a run, parsed (the reader has checked its types), or an
// empty object: every key is optional, and what a run folder does not
// record is shown as "not recorded".
json ParseSummary(const run::RunData& run) {
  if (run.summary_json.empty()) return json::object();
  return json::parse(run.summary_json);
}

constexpr const char* kNotRecorded = "not recorded";

// The value at a path of keys, or nullptr when any is missing.
const json* At(const json& s, std::initializer_list<const char*> path) {
  const json* j = &s;
  for (const char* k : path) {
    if (!j->is_object() || !j->contains(k)) return nullptr;
    j = &(*j)[k];
  }
  return j;
}

std::optional<double> Number(const json& s, std::initializer_list<const char*> path) {
  const json* j = At(s, path);
  if (!j || !j->is_number()) return std::nullopt;
  return j->get<double>();
}

std::string Text(const json& s, const char* key, const std::string& fallback = kNotRecorded) {
  const json* j = At(s, {key});
  return j && j->is_string() ? j->get<std::string>() : fallback;
}

// The paper's settings against this run's, where they differ.
std::vector<std::array<std::string, 3>> Deviations(const json& s) {
  std::vector<std::array<std::string, 3>> out;
  const json* settings = At(s, {"settings"});
  if (!settings) return out;
  const json& g = *settings;
  auto vec = [&](const char* k) { return g.contains(k) ? SettingText(g[k]) : std::string(kNotRecorded); };
  auto check = [&](const char* key, const std::string& paper, const std::string& ours) {
    if (paper != ours) out.push_back({key, paper, ours});
  };
  check("Q (leader, followers)", "[1, 1, 1], [1, 1, 1]", vec("q_leader") + ", " + vec("q_follower"));
  check("R (leader, followers)", "[1, 1, 1], [1, 1, 1]", vec("r_leader") + ", " + vec("r_follower"));
  check("C", "[0.2, 0.2, 0.2]", vec("c"));
  check("D", "[0.4, 0.4, 0.4]", vec("d"));
  check("weight scale on Q", "1", vec("weight_scale"));
  check("varsigma_1", "1e-05", vec("tolerance"));
  const std::string limiter = Text(g, "limiter");
  check("command limiter", "none",
        limiter == "none" || limiter == kNotRecorded ? limiter : limiter + ", " + vec("dv_max_mps") + " m/s");
  check("K_p", "[100, 1, 10]", vec("kp"));
  check("K_d", "[30, 0.3, 3]", vec("kd"));
  check("actuator lag (s)", "none", vec("actuator_tau_s"));
  check("cruise velocity (m/s)", "[30.45, 0, 0]", vec("cruise_velocity_mps"));
  return out;
}

std::vector<ReportRow> RowsAgainstPaper(const json& s, const run::RunData& run) {
  std::vector<ReportRow> rows;
  const std::string leader = Text(s, "leader");
  rows.push_back({"leader", "s4", leader, leader == kNotRecorded ? "–" : (leader == "s4" ? "same" : "differs")});
  const std::string paper_map = "s1→2, s2→1, s3→6, s5→4, s6→5, s7→3";
  if (const json* a = At(s, {"assignment"}); a && a->is_object()) {
    std::string mapping;
    for (auto it = a->begin(); it != a->end(); ++it) {
      if (it.value().get<int>() == 0) continue;
      mapping += (mapping.empty() ? "" : ", ") + it.key() + "→" + std::to_string(it.value().get<int>());
    }
    rows.push_back({"assignment", paper_map, mapping, mapping == paper_map ? "same" : "differs"});
  } else {
    rows.push_back({"assignment", paper_map, kNotRecorded, "–"});
  }
  const auto cost = Number(s, {"assignment_cost_m"}), opt = Number(s, {"optimal_assignment_cost_m"});
  rows.push_back({"assignment cost (m)", "not printed (147.36 for its mapping)",
                  cost ? Fmt("%.2f", *cost) + (opt ? " (optimum " + Fmt("%.2f", *opt) + ")" : "") : kNotRecorded,
                  cost ? Fmt("%+.2f", *cost - 147.36) : "–"});
  if (const json* w = At(s, {"w0_m2"})) {
    double w0[3];
    for (int a = 0; a < 3; ++a) w0[a] = (*w)[a].get<double>();
    double d0[3] = {w0[0] - kPaperW0[0], w0[1] - kPaperW0[1], w0[2] - kPaperW0[2]};
    rows.push_back({"w(0) (m²)", Vec3(kPaperW0), Vec3(w0), Vec3(d0, "%+.2f")});
  } else {
    rows.push_back({"w(0) (m²)", Vec3(kPaperW0), kNotRecorded, "–"});
  }
  // The paper's time is to max w <= 1 m^2; compare with it only at that
  // threshold, whatever varsigma_2 the scene used.
  const double threshold = Number(s, {"converged_w_m2"}).value_or(1.0);
  auto time_text = [](const json* v) {
    return !v ? std::string(kNotRecorded) : v->is_null() ? std::string("never") : Fmt("%.2f", v->get<double>());
  };
  const json* t1 = At(s, {"t_converged_1m2_s"});
  if (!t1 && threshold == 1.0) t1 = At(s, {"t_converged_s"});
  rows.push_back({"time to max w ≤ 1 m² (s)", Fmt("%.2f", kPaperTConverged), time_text(t1),
                  t1 && !t1->is_null() ? Fmt("%+.2f", t1->get<double>() - kPaperTConverged) : "–"});
  if (threshold != 1.0) {
    rows.push_back({"time to max w ≤ " + Fmt("%g", threshold) + " m² (s), this scene's ς2", "not printed",
                    time_text(At(s, {"t_converged_s"})), "–"});
  }
  if (!run.w_t_s.empty() && run.w_t_s.back() >= 40.0) {
    const Eigen::Vector3d w40 = run::WAt(run, 40.0);
    double w[3] = {w40.x(), w40.y(), w40.z()};
    double d[3] = {w[0] - kPaperW40[0], w[1] - kPaperW40[1], w[2] - kPaperW40[2]};
    rows.push_back({"w(40 s) (m²)", Vec3(kPaperW40, "%.3f"), Vec3(w, "%.3f"), Vec3(d, "%+.3f")});
  } else {
    rows.push_back({"w(40 s) (m²)", Vec3(kPaperW40, "%.3f"), run.w_t_s.empty() ? "no w.csv" : "run shorter than 40 s", "–"});
  }
  const auto sep = Number(s, {"min_separation_m"}), sep_t = Number(s, {"min_separation_t_s"});
  rows.push_back({"minimum separation (m)", "not printed (\"no close contact\")",
                  sep ? Fmt("%.2f", *sep) + (sep_t ? " at t = " + Fmt("%.2f", *sep_t) + " s" : "") : kNotRecorded, "–"});
  const auto ta = Number(s, {"trim", "alpha_deg"}), tt = Number(s, {"trim", "thrust_N"});
  rows.push_back({"trim α (deg), T (N)", Fmt("%.3f", kPaperTrimAlphaDeg) + ", " + Fmt("%.1f", kPaperTrimThrustN),
                  ta && tt ? Fmt("%.3f", *ta) + ", " + Fmt("%.2f", *tt) : kNotRecorded,
                  ta && tt ? Fmt("%+.3f", *ta - kPaperTrimAlphaDeg) + ", " + Fmt("%+.1f", *tt - kPaperTrimThrustN) : "–"});
  return rows;
}

std::vector<SettingDifference> SettingsDiff(const json& sa, const json& sb) {
  const json ga = sa.value("settings", json::object()), gb = sb.value("settings", json::object());
  auto text = [](const json& j, const std::string& k) { return j.contains(k) ? SettingText(j[k]) : std::string("(not set)"); };
  std::set<std::string> keys;
  for (auto it = ga.begin(); it != ga.end(); ++it) keys.insert(it.key());
  for (auto it = gb.begin(); it != gb.end(); ++it) keys.insert(it.key());
  std::vector<SettingDifference> out;
  for (const std::string& k : keys) {
    if (!ga.contains(k) || !gb.contains(k) || ga[k] != gb[k]) out.push_back({k, text(ga, k), text(gb, k)});
  }
  return out;
}

}  // namespace

std::vector<ReportRow> CompareWithPaper(const run::RunData& run) {
  return RowsAgainstPaper(ParseSummary(run), run);
}

void WriteReport(const run::RunData& run, const fs::path& dir, const std::vector<std::string>& figure_files,
                 const std::vector<std::string>& stills, const std::vector<std::string>& videos) {
  const json s = ParseSummary(run);
  const std::vector<ReportRow> rows = RowsAgainstPaper(s, run);
  const auto dev = Deviations(s);
  const std::string scene = s.value("scene", run.scene);
  const std::string reproduce = ReproduceCommand(s);

  std::ostringstream md;
  md << "# uavform run report: " << scene << "\n\n" << s.value("description", "") << "\n\n";
  md << "Status: **" << Text(s, "status") << "**";
  if (!Text(s, "status_message", "").empty()) md << " (" << Text(s, "status_message") << ")";
  if (const auto t = Number(s, {"t_stop_s"})) md << "; simulated to " << Fmt("%.2f", *t) << " s";
  if (const auto w = Number(s, {"wall_time_s"})) md << " in " << Fmt("%.2f", *w) << " s";
  md << ".\n\n";
  md << "## Settings that differ from the paper\n\n";
  if (dev.empty()) {
    md << "None of the compared settings differ.\n\n";
  } else {
    md << "| setting | paper | this run |\n|---|---|---|\n";
    for (const auto& d : dev) md << "| " << d[0] << " | " << d[1] << " | " << d[2] << " |\n";
    md << "\nWhy: docs/paper-comparison.md. In short, the printed weights ask for velocity changes of about 1 km/s, "
          "the printed thrust gain is weaker than the drag slope, and the paper's PD needs a realisation of its "
          "derivative (first-order actuators here).\n\n";
  }
  md << "## This run against the paper\n\nPaper: Zhu & Wu, Drones 2025, 9(6), 439, Section 5.\n\n";
  md << "| quantity | paper | this run | difference |\n|---|---|---|---|\n";
  for (const auto& r : rows) md << "| " << r.quantity << " | " << r.paper << " | " << r.run << " | " << r.difference << " |\n";
  if (!stills.empty()) {
    md << "\n## 3-D views (Figs. 4 and 5)\n\n";
    for (const auto& st : stills) md << "![" << st << "](" << st << ")\n\n";
  }
  if (!videos.empty()) {
    md << "\n## Videos\n\n";
    for (const auto& v : videos) md << "- [" << v << "](" << v << ")\n";
  }
  md << "\n## Figures\n\n";
  for (const auto& f : figure_files) md << "![" << f << "](" << f << ")\n\n";
  md << "## Reproduce\n\n```sh\n" << reproduce << "\n```\n";
  io::WriteFileAtomic(dir / "report.md", md.str(), "WriteReport()");

  std::ostringstream h;
  h << HtmlHead("uavform: " + scene);
  h << "<h1>uavform run report: " << Html(scene) << "</h1>\n<p>" << Html(s.value("description", "")) << "</p>\n";
  h << "<p>Status: <b>" << Html(Text(s, "status")) << "</b> " << Html(Text(s, "status_message", "")) << "</p>\n";
  h << "<h2>Settings that differ from the paper</h2>\n";
  if (dev.empty()) {
    h << "<p>None of the compared settings differ.</p>\n";
  } else {
    h << "<table><tr><th>setting</th><th>paper</th><th>this run</th></tr>\n";
    for (const auto& d : dev) h << "<tr><td>" << Html(d[0]) << "</td><td>" << Html(d[1]) << "</td><td>" << Html(d[2]) << "</td></tr>\n";
    h << "</table>\n";
  }
  h << "<h2>This run against the paper</h2>\n<p>Paper: Zhu &amp; Wu, Drones 2025, 9(6), 439, Section 5.</p>\n";
  h << "<table><tr><th>quantity</th><th>paper</th><th>this run</th><th>difference</th></tr>\n";
  for (const auto& r : rows) {
    h << "<tr><td>" << Html(r.quantity) << "</td><td>" << Html(r.paper) << "</td><td>" << Html(r.run) << "</td><td>"
      << Html(r.difference) << "</td></tr>\n";
  }
  h << "</table>\n";
  if (!stills.empty()) {
    h << "<h2>3-D views (Figs. 4 and 5)</h2>\n";
    for (const auto& st : stills) h << "<img src=\"" << Html(st) << "\" alt=\"" << Html(st) << "\">\n";
  }
  if (!videos.empty()) {
    h << "<h2>Videos</h2>\n";
    for (const auto& v : videos) {
      h << "<figure><video controls preload=metadata width=960 src=\"" << Html(v) << "\"></video><figcaption><a href=\""
        << Html(v) << "\">" << Html(v) << "</a></figcaption></figure>\n";
    }
  }
  h << "<h2>Figures</h2>\n";
  for (const auto& f : figure_files) h << "<img src=\"" << Html(f) << "\" alt=\"" << Html(f) << "\">\n";
  h << "<h2>Reproduce</h2>\n<pre>" << Html(reproduce) << "</pre>\n</html>\n";
  io::WriteFileAtomic(dir / "report.html", h.str(), "WriteReport()");
}

std::vector<SettingDifference> DifferingSettings(const run::RunData& a, const run::RunData& b) {
  return SettingsDiff(ParseSummary(a), ParseSummary(b));
}

void WriteComparisonReport(const run::RunData& a, const fs::path& a_dir, const run::RunData& b,
                           const fs::path& b_dir, const fs::path& dir, const std::vector<std::string>& figure_files) {
  const json sa = ParseSummary(a), sb = ParseSummary(b);
  const std::vector<ReportRow> ra = RowsAgainstPaper(sa, a), rb = RowsAgainstPaper(sb, b);
  const std::vector<SettingDifference> diff = SettingsDiff(sa, sb);
  const std::string name_a = sa.value("scene", a.scene), name_b = sb.value("scene", b.scene);
  auto status = [](const json& s) {
    std::string st = Text(s, "status");
    if (!Text(s, "status_message", "").empty()) st += " (" + Text(s, "status_message") + ")";
    return st;
  };

  std::ostringstream md;
  md << "# uavform comparison: " << name_a << " (A) and " << name_b << " (B)\n\n";
  md << "- A: `" << a_dir.string() << "`, " << sa.value("description", "") << "; status **" << status(sa) << "**\n";
  md << "- B: `" << b_dir.string() << "`, " << sb.value("description", "") << "; status **" << status(sb) << "**\n\n";
  md << "In the figures A is drawn solid and B dashed.\n\n## Settings that differ\n\n";
  if (diff.empty()) {
    md << "None: both runs have the same scene settings.\n\n";
  } else {
    md << "| setting | A | B |\n|---|---|---|\n";
    for (const auto& d : diff) md << "| " << d.key << " | " << d.a << " | " << d.b << " |\n";
    md << "\n";
  }
  md << "## Both runs against the paper\n\nPaper: Zhu & Wu, Drones 2025, 9(6), 439, Section 5.\n\n";
  md << "| quantity | paper | A | B |\n|---|---|---|---|\n";
  for (size_t i = 0; i < ra.size() && i < rb.size(); ++i) {
    md << "| " << ra[i].quantity << " | " << ra[i].paper << " | " << ra[i].run << " | " << rb[i].run << " |\n";
  }
  md << "\n## Figures\n\n";
  for (const auto& f : figure_files) md << "![" << f << "](" << f << ")\n\n";
  md << "## Reproduce\n\n```sh\nuavform figures " << a_dir.string() << " --compare " << b_dir.string() << " --out "
     << dir.string() << "\n```\n";
  io::WriteFileAtomic(dir / "compare.md", md.str(), "WriteComparisonReport()");

  std::ostringstream h;
  h << HtmlHead("uavform: " + name_a + " and " + name_b);
  h << "<h1>uavform comparison: " << Html(name_a) << " (A) and " << Html(name_b) << " (B)</h1>\n<ul>\n";
  h << "<li>A: <code>" << Html(a_dir.string()) << "</code>, " << Html(sa.value("description", "")) << "; status <b>"
    << Html(status(sa)) << "</b></li>\n";
  h << "<li>B: <code>" << Html(b_dir.string()) << "</code>, " << Html(sb.value("description", "")) << "; status <b>"
    << Html(status(sb)) << "</b></li>\n</ul>\n<p>In the figures A is drawn solid and B dashed.</p>\n";
  h << "<h2>Settings that differ</h2>\n";
  if (diff.empty()) {
    h << "<p>None: both runs have the same scene settings.</p>\n";
  } else {
    h << "<table><tr><th>setting</th><th>A</th><th>B</th></tr>\n";
    for (const auto& d : diff) h << "<tr><td>" << Html(d.key) << "</td><td>" << Html(d.a) << "</td><td>" << Html(d.b) << "</td></tr>\n";
    h << "</table>\n";
  }
  h << "<h2>Both runs against the paper</h2>\n<p>Paper: Zhu &amp; Wu, Drones 2025, 9(6), 439, Section 5.</p>\n";
  h << "<table><tr><th>quantity</th><th>paper</th><th>A</th><th>B</th></tr>\n";
  for (size_t i = 0; i < ra.size() && i < rb.size(); ++i) {
    h << "<tr><td>" << Html(ra[i].quantity) << "</td><td>" << Html(ra[i].paper) << "</td><td>" << Html(ra[i].run)
      << "</td><td>" << Html(rb[i].run) << "</td></tr>\n";
  }
  h << "</table>\n<h2>Figures</h2>\n";
  for (const auto& f : figure_files) h << "<img src=\"" << Html(f) << "\" alt=\"" << Html(f) << "\">\n";
  h << "<h2>Reproduce</h2>\n<pre>uavform figures " << Html(a_dir.string()) << " --compare " << Html(b_dir.string())
    << " --out " << Html(dir.string()) << "</pre>\n</html>\n";
  io::WriteFileAtomic(dir / "compare.html", h.str(), "WriteComparisonReport()");
}

}  // namespace uavform::figures
