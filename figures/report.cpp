#include "figures/report.hpp"

#include "figures/figure_data.hpp"
#include "figures/report_text.hpp"
#include "io/atomic_write.hpp"

#include <algorithm>
#include <array>
#include <optional>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

namespace uavform::figures {
namespace {

namespace fs = std::filesystem;
using detail::Fmt;
using detail::Html;
using detail::HtmlHead;
using detail::ShellCommand;

// The paper's printed values (Section 5 and Table 2).
constexpr double kPaperW0[3] = {323.02, 357.29, 1162.68};
constexpr double kPaperW40[3] = {0.682, 0.738, 0.762};
constexpr double kPaperTConverged = 33.54;
constexpr double kPaperTrimAlphaDeg = 7.681, kPaperTrimThrustN = 240.4;
// Section 5's starts (m) and the hexagon's slots d_i (m) relative to the leader.
const std::pair<const char*, Eigen::Vector3d> kPaperStarts[7] = {
    {"s1", {38.38, 21.82, 512.38}}, {"s2", {25.56, 17.20, 493.64}}, {"s3", {29.06, 7.90, 484.28}},
    {"s4", {4.22, 19.70, 509.82}},  {"s5", {-16.00, 4.92, 486.92}}, {"s6", {-5.12, 38.98, 532.92}},
    {"s7", {-4.04, -10.42, 528.44}}};
const Eigen::Vector3d kPaperSlots[6] = {{30, 0, 0}, {20, 20, 0}, {-20, -20, 0}, {-30, 0, 0}, {-20, 20, 0}, {20, -20, 0}};
constexpr double kSameScenarioTolM = 1e-3;

std::string Vec3(const double* v, const char* f = "%.2f") {
  return "[" + Fmt(f, v[0]) + ", " + Fmt(f, v[1]) + ", " + Fmt(f, v[2]) + "]";
}

constexpr const char* kNotRecorded = "not recorded";

// A recorded setting for people ("[1, 1, 1]", "0.1", "tanh"), or "not recorded".
std::string Shown(const std::optional<Eigen::Vector3d>& v) {
  return v ? "[" + Fmt("%g", v->x()) + ", " + Fmt("%g", v->y()) + ", " + Fmt("%g", v->z()) + "]" : kNotRecorded;
}
std::string Shown(const std::optional<double>& v) { return v ? Fmt("%g", *v) : kNotRecorded; }
std::string Shown(const std::optional<std::string>& v) { return v.value_or(kNotRecorded); }

// The run's summary (the reader has checked it), or an empty one: every key
// is optional, and what a run folder does not record is "not recorded".
run::RunSummary SummaryOf(const run::RunData& run) { return run.summary.value_or(run::RunSummary{}); }

// The command that reproduces the run: the one recorded in summary.json, or
// (for runs made by older versions or other programs) `uavform run SCENE`.
std::string ReproduceCommand(const run::RunSummary& s) {
  if (s.command && !s.command->empty()) return ShellCommand(*s.command);
  const std::string source = s.scene_source.value_or("");
  if (source.empty() || source.find("built-in") != std::string::npos) return "uavform run";
  return ShellCommand({"uavform", "run", source});
}

// "completed" or "envelope_exit (UAV s3 left ...)".
std::string StatusText(const run::RunSummary& s) {
  std::string st = Shown(s.status);
  if (!s.status_message.value_or("").empty()) st += " (" + *s.status_message + ")";
  return st;
}

// A setting the paper does not have (it flies its game in calm air with no
// filter): its name, the paper's value and this run's, for people.
struct NewerSetting {
  std::string key, paper, run;
};

constexpr const char* kPaperController = "the game (sng)";

// "Dryden, W20 = 23.15 m/s (severe), per_uav field, seed 1".
std::string TurbulenceText(const run::AtmosphereSummary& a) {
  if (*a.turbulence_model == "none") return "none";
  std::string o = *a.turbulence_model == "dryden" ? "Dryden" : *a.turbulence_model;
  if (a.turbulence_w20_mps) {
    o += ", W20 = " + Fmt("%.2f", *a.turbulence_w20_mps) + " m/s";
    // MIL-F-8785C's light, moderate and severe: W20 = 15, 30 and 45 kt.
    const char* names[3] = {"light", "moderate", "severe"};
    for (int k = 0; k < 3; ++k) {
      if (std::abs(*a.turbulence_w20_mps - 15.0 * (k + 1) * 1852.0 / 3600.0) < 0.005) o += std::string(" (") + names[k] + ")";
    }
  }
  if (a.turbulence_field) o += ", " + *a.turbulence_field + " field";
  if (a.turbulence_seed) o += ", seed " + std::to_string(*a.turbulence_seed);
  return o;
}

// The gusts: "at 5 s, 100 m, [0, 3, 0] m/s", the first three, and how many in all.
std::string GustsText(const run::AtmosphereSummary& a) {
  const std::vector<double>& start = *a.gust_start_s;
  if (start.empty()) return "none";
  const size_t shown = std::min<size_t>(start.size(), 3);
  std::string o;
  for (size_t k = 0; k < shown; ++k) {
    o += (k ? "; " : "") + std::string("at ") + Fmt("%g", start[k]) + " s";
    if (a.gust_length_m && k < a.gust_length_m->size()) o += ", " + Fmt("%g", (*a.gust_length_m)[k]) + " m";
    if (a.gust_amplitude_mps && k < a.gust_amplitude_mps->size()) o += ", " + Shown((*a.gust_amplitude_mps)[k]) + " m/s";
  }
  if (start.size() > shown) o += "; " + std::to_string(start.size()) + " gusts in all";
  return o;
}

// "on: D = 7 m, sensing radius 60 m, ..." or "none".
std::string SafetyText(const run::SafetySummary& f) {
  if (!*f.enabled) return "none";
  std::string o = "on";
  auto add = [&](const char* name, const std::optional<double>& v, const char* unit) {
    if (v) o += std::string(o == "on" ? ": " : ", ") + name + Fmt("%g", *v) + unit;
  };
  add("D = ", f.min_distance_m, " m");
  add("sensing radius ", f.sensing_radius_m, " m");
  add("α1 = ", f.alpha1_per_s, " 1/s");
  add("α2 = ", f.alpha2_per_s, " 1/s");
  add("τv = ", f.tau_v_s, " s");
  add("leader share ", f.leader_share, "");
  add("stall margin ", f.stall_margin_mps, " m/s");
  return o;
}

// The controller, the air and the safety filter as summary.json records
// them (a run folder written before they could be set has none of them).
std::vector<NewerSetting> NewerSettings(const run::RunSummary& s) {
  std::vector<NewerSetting> out;
  if (s.controller_kind) {
    const std::string& k = *s.controller_kind;
    const std::string gain = s.controller_gain_per_s ? ", k = " + Fmt("%g", *s.controller_gain_per_s) + " 1/s" : "";
    out.push_back({"controller", kPaperController, k == "sng" ? kPaperController : k + gain});
  }
  const run::AtmosphereSummary& a = s.atmosphere;
  if (a.wind_steady_mps) {
    const bool log = a.wind_shear.value_or("none") == "log";
    std::string w = a.wind_steady_mps->isZero(0.0) ? "calm" : Shown(a.wind_steady_mps) + " m/s";
    if (log && w != "calm") w += " at 6.096 m above the ground, log shear (z0 = " + Shown(a.wind_z0_m) + " m)";
    out.push_back({"wind", "calm", w});
  }
  if (a.turbulence_model) out.push_back({"turbulence", "none", TurbulenceText(a)});
  if (a.gust_start_s) out.push_back({"gusts", "none", GustsText(a)});
  if (s.safety.enabled) out.push_back({"safety filter", "none", SafetyText(s.safety)});
  return out;
}

// The newer settings that differ from the paper's game in calm air with no filter.
std::vector<std::array<std::string, 3>> NewerDeviations(const run::RunSummary& s) {
  std::vector<std::array<std::string, 3>> out;
  for (const NewerSetting& n : NewerSettings(s)) {
    if (n.paper != n.run) out.push_back({n.key, n.paper, n.run});
  }
  return out;
}

// What the paper's numbers are not comparable with in this run, for people
// ("" when it flew the game in calm air with no filter): the controller
// first, then the air and the filter.
std::string PaperComparisonNote(const run::RunSummary& s) {
  std::string note;
  std::vector<std::string> other;
  for (const auto& d : NewerDeviations(s)) {
    if (d[0] == "controller") {
      note = "The paper's numbers are for its Stackelberg–Nash game (Algorithm 1); this run flew the " + *s.controller_kind +
             " baseline, so the differences below are between two controllers, not a check of the reproduction.";
    } else {
      other.push_back(d[0] == "wind" ? "a steady wind" : d[0] == "safety filter" ? "the safety filter on" : d[0]);
    }
  }
  if (other.empty()) return note;
  std::string had;
  for (size_t k = 0; k < other.size(); ++k) had += (k == 0 ? "" : k + 1 == other.size() ? " and " : ", ") + other[k];
  return note + (note.empty() ? "" : " ") + "The paper's numbers are in calm air without a safety filter; this run had " + had + ".";
}

// The paper's settings against this run's, where they differ.
std::vector<std::array<std::string, 3>> Deviations(const run::RunSummary& s) {
  std::vector<std::array<std::string, 3>> out;
  if (run::SettingEntries(s.settings).empty()) return out;  // no "settings" recorded
  const run::SettingsSummary& g = s.settings;
  auto check = [&](const char* key, const std::string& paper, const std::string& ours) {
    if (paper != ours) out.push_back({key, paper, ours});
  };
  check("Q (leader, followers)", "[1, 1, 1], [1, 1, 1]", Shown(g.q_leader) + ", " + Shown(g.q_follower));
  check("R (leader, followers)", "[1, 1, 1], [1, 1, 1]", Shown(g.r_leader) + ", " + Shown(g.r_follower));
  check("C", "[0.2, 0.2, 0.2]", Shown(g.c));
  check("D", "[0.4, 0.4, 0.4]", Shown(g.d));
  check("weight scale on Q", "1", Shown(g.weight_scale));
  check("varsigma_1", "1e-05", Shown(g.tolerance));
  const std::string limiter = Shown(g.limiter);
  check("command limiter", "none",
        limiter == "none" || limiter == kNotRecorded ? limiter : limiter + ", " + Shown(g.dv_max_mps) + " m/s");
  check("K_p", "[100, 1, 10]", Shown(g.kp));
  check("K_d", "[30, 0.3, 3]", Shown(g.kd));
  check("actuator lag (s)", "none", Shown(g.actuator_tau_s));
  check("cruise velocity (m/s)", "[30.45, 0, 0]", Shown(g.cruise_velocity_mps));
  return out;
}

// The leader, the mapping and its cost against the paper's.
void AssignmentRows(const run::RunSummary& s, std::vector<ReportRow>& rows) {
  const std::string leader = Shown(s.leader);
  rows.push_back({"leader", "s4", leader, leader == kNotRecorded ? "–" : (leader == "s4" ? "same" : "differs")});
  const std::string paper_map = "s1→2, s2→1, s3→6, s5→4, s6→5, s7→3";
  if (s.assignment) {
    std::string mapping;
    for (const auto& [id, slot] : *s.assignment) {
      if (slot != 0) mapping += (mapping.empty() ? "" : ", ") + id + "→" + std::to_string(slot);
    }
    rows.push_back({"assignment", paper_map, mapping, mapping == paper_map ? "same" : "differs"});
  } else {
    rows.push_back({"assignment", paper_map, kNotRecorded, "–"});
  }
  const auto cost = s.assignment_cost_m, opt = s.optimal_assignment_cost_m;
  rows.push_back({"assignment cost (m)", "not printed (147.36 for its mapping)",
                  cost ? Fmt("%.2f", *cost) + (opt ? " (optimum " + Fmt("%.2f", *opt) + ")" : "") : kNotRecorded,
                  cost ? Fmt("%+.2f", *cost - 147.36) : "–"});
}

// w(0), the convergence time and w(40 s) against the paper's.
void ConvergenceRows(const run::RunSummary& s, const run::RunData& run, std::vector<ReportRow>& rows) {
  if (s.w0_m2) {
    const double w0[3] = {s.w0_m2->x(), s.w0_m2->y(), s.w0_m2->z()};
    const double d0[3] = {w0[0] - kPaperW0[0], w0[1] - kPaperW0[1], w0[2] - kPaperW0[2]};
    rows.push_back({"w(0) (m²)", Vec3(kPaperW0), Vec3(w0), Vec3(d0, "%+.2f")});
  } else {
    rows.push_back({"w(0) (m²)", Vec3(kPaperW0), kNotRecorded, "–"});
  }
  // The paper's time is to max w <= 1 m^2; compare with it only at that
  // threshold, whatever varsigma_2 the scene used.
  const double threshold = s.converged_w_m2.value_or(1.0);
  auto time_text = [](const run::Nullable<double>& v) {
    return !v ? std::string(kNotRecorded) : !*v ? std::string("never") : Fmt("%.2f", **v);
  };
  run::Nullable<double> t1 = s.t_converged_1m2_s;
  if (!t1 && threshold == 1.0) t1 = s.t_converged_s;
  rows.push_back({"time to max w ≤ 1 m² (s)", Fmt("%.2f", kPaperTConverged), time_text(t1),
                  t1 && *t1 ? Fmt("%+.2f", **t1 - kPaperTConverged) : "–"});
  if (threshold != 1.0) {
    rows.push_back({"time to max w ≤ " + Fmt("%g", threshold) + " m² (s), this scene's ς2", "not printed",
                    time_text(s.t_converged_s), "–"});
  }
  if (!run.w_t_s.empty() && run.w_t_s.back() >= 40.0) {
    const Eigen::Vector3d w40 = run::WAt(run, 40.0);
    const double w[3] = {w40.x(), w40.y(), w40.z()};
    const double d[3] = {w[0] - kPaperW40[0], w[1] - kPaperW40[1], w[2] - kPaperW40[2]};
    rows.push_back({"w(40 s) (m²)", Vec3(kPaperW40, "%.3f"), Vec3(w, "%.3f"), Vec3(d, "%+.3f")});
  } else {
    rows.push_back({"w(40 s) (m²)", Vec3(kPaperW40, "%.3f"), run.w_t_s.empty() ? "no w.csv" : "run shorter than 40 s", "–"});
  }
}

std::vector<ReportRow> RowsAgainstPaper(const run::RunSummary& s, const run::RunData& run) {
  std::vector<ReportRow> rows;
  AssignmentRows(s, rows);
  ConvergenceRows(s, run, rows);
  const auto sep = s.min_separation_m, sep_t = s.min_separation_t_s;
  rows.push_back({"minimum separation (m)", "not printed (\"no close contact\")",
                  sep ? Fmt("%.2f", *sep) + (sep_t ? " at t = " + Fmt("%.2f", *sep_t) + " s" : "") : kNotRecorded, "–"});
  const auto ta = s.trim.alpha_deg, tt = s.trim.thrust_N;
  rows.push_back({"trim α (deg), T (N)", Fmt("%.3f", kPaperTrimAlphaDeg) + ", " + Fmt("%.1f", kPaperTrimThrustN),
                  ta && tt ? Fmt("%.3f", *ta) + ", " + Fmt("%.2f", *tt) : kNotRecorded,
                  ta && tt ? Fmt("%+.3f", *ta - kPaperTrimAlphaDeg) + ", " + Fmt("%+.1f", *tt - kPaperTrimThrustN) : "–"});
  return rows;
}

std::vector<SettingDifference> SettingsDiff(const run::RunSummary& sa, const run::RunSummary& sb) {
  const std::vector<run::SettingEntry> ga = run::SettingEntries(sa.settings), gb = run::SettingEntries(sb.settings);
  auto find = [](const std::vector<run::SettingEntry>& g, const std::string& k) -> const run::SettingEntry* {
    for (const auto& e : g) {
      if (e.key == k) return &e;
    }
    return nullptr;
  };
  std::set<std::string> keys;
  for (const auto& e : ga) keys.insert(e.key);
  for (const auto& e : gb) keys.insert(e.key);
  std::vector<SettingDifference> out;
  for (const std::string& k : keys) {
    const run::SettingEntry *a = find(ga, k), *b = find(gb, k);
    if (!a || !b || a->exact != b->exact) out.push_back({k, a ? a->shown : "(not set)", b ? b->shown : "(not set)"});
  }
  // Then the controller, the air and the filter, in NewerSettings' order.
  const std::vector<NewerSetting> na = NewerSettings(sa), nb = NewerSettings(sb);
  for (const char* k : {"controller", "wind", "turbulence", "gusts", "safety filter"}) {
    auto shown = [&](const std::vector<NewerSetting>& n) {
      for (const auto& e : n) {
        if (e.key == k) return e.run;
      }
      return std::string("(not set)");
    };
    const std::string a = shown(na), b = shown(nb);
    if (a != b) out.push_back({k, a, b});
  }
  return out;
}

// The report's sections, as Markdown and as HTML.
struct RunReportParts {
  std::string scene, description, status, status_message, reproduce;
  std::optional<double> t_stop_s, wall_time_s;
  std::vector<std::array<std::string, 3>> deviations;  // of the paper's settings
  std::vector<std::array<std::string, 3>> newer;       // controller, air and filter
  std::string paper_note;                              // what the paper's numbers are not comparable with
  std::vector<ReportRow> rows;
  double conflict_distance_m = 0;
  std::vector<ConflictEvent> conflicts;
  bool paper_scenario = true;  // IsPaperScenario: compared with the paper; else its own numbers alone
  bool settings_recorded = true;  // summary.json has "settings"
};

constexpr size_t kConflictsListed = 50;

// "Conflict events": the pairs that came closer than D, as a table.
std::string ConflictsIntro(const RunReportParts& p) {
  if (p.conflicts.empty()) return "None: no two UAVs came closer than D = " + Fmt("%g", p.conflict_distance_m) + " m.";
  return std::to_string(p.conflicts.size()) + " times two UAVs came closer than D = " + Fmt("%g", p.conflict_distance_m) +
         " m (the safety filter's distance)" +
         (p.conflicts.size() > kConflictsListed ? "; the first " + std::to_string(kConflictsListed) + " by start" : "") + ".";
}
// A distance below D to the centimetre, rounded down: 6.9995 m is "6.99",
// never "7.00" in a table of distances below 7 m.
std::string CentimetresBelow(double d_m) { return Fmt("%.2f", std::floor(d_m * 100.0) / 100.0); }

std::vector<std::array<std::string, 4>> ConflictRows(const RunReportParts& p) {
  std::vector<std::array<std::string, 4>> rows;
  for (size_t i = 0; i < p.conflicts.size() && i < kConflictsListed; ++i) {
    const ConflictEvent& c = p.conflicts[i];
    rows.push_back({c.a + ", " + c.b, Fmt("%.2f", c.start_s), Fmt("%.2f", c.end_s),
                    CentimetresBelow(c.closest_m) + " at t = " + Fmt("%.2f", c.closest_t_s) + " s"});
  }
  return rows;
}

RunReportParts PartsOf(const run::RunData& run) {
  const run::RunSummary s = SummaryOf(run);
  return {s.scene.value_or(run.scene), s.description.value_or(""), Shown(s.status), s.status_message.value_or(""),
          ReproduceCommand(s), s.t_stop_s, s.wall_time_s, Deviations(s), NewerDeviations(s), PaperComparisonNote(s),
          RowsAgainstPaper(s, run), run.conflict_distance_m, ConflictEvents(run), IsPaperScenario(run),
          !run::SettingEntries(s.settings).empty()};
}

constexpr const char* kNewerSettingsWhy =
    "The paper flies its game (Algorithm 1) in calm air with no safety filter; docs/scene-format.md describes the "
    "baseline controllers, the air and the filter.";

// What the settings section says when it has no row: that nothing differs,
// or, for a run folder whose summary.json records no settings, that there
// was nothing to compare.
std::string NoDifferenceText(const RunReportParts& p) {
  return p.settings_recorded ? "None of the compared settings differ."
                             : "Not recorded: this run folder's summary.json holds no settings to compare.";
}

// "Settings that differ from the paper": the paper's settings, then the controller, the air and the filter.
std::string SettingsMarkdown(const RunReportParts& p) {
  std::ostringstream md;
  md << "## Settings that differ from the paper\n\n";
  if (p.deviations.empty() && p.newer.empty()) {
    md << NoDifferenceText(p) << "\n\n";
    return md.str();
  }
  md << "| setting | paper | this run |\n|---|---|---|\n";
  for (const auto* rows : {&p.deviations, &p.newer}) {
    for (const auto& d : *rows) md << "| " << d[0] << " | " << d[1] << " | " << d[2] << " |\n";
  }
  if (!p.deviations.empty()) {
    md << "\nWhy: docs/paper-comparison.md. In short, the printed weights ask for velocity changes of about 1 km/s, "
          "the printed thrust gain is weaker than the drag slope, and the paper's PD needs a realisation of its "
          "derivative (first-order actuators here).\n\n";
  }
  if (!p.newer.empty()) md << (p.deviations.empty() ? "\n" : "") << kNewerSettingsWhy << "\n\n";
  return md.str();
}

std::string SettingsHtml(const RunReportParts& p) {
  std::ostringstream h;
  h << "<h2>Settings that differ from the paper</h2>\n";
  if (p.deviations.empty() && p.newer.empty()) {
    h << "<p>" << Html(NoDifferenceText(p)) << "</p>\n";
    return h.str();
  }
  h << "<table><tr><th>setting</th><th>paper</th><th>this run</th></tr>\n";
  for (const auto* rows : {&p.deviations, &p.newer}) {
    for (const auto& d : *rows) h << "<tr><td>" << Html(d[0]) << "</td><td>" << Html(d[1]) << "</td><td>" << Html(d[2]) << "</td></tr>\n";
  }
  h << "</table>\n";
  if (!p.newer.empty()) h << "<p>" << Html(kNewerSettingsWhy) << "</p>\n";
  return h.str();
}

// A figure in the report: an image, or a link to a PDF (which cannot be an <img>).
bool IsPdf(const std::string& file) { return fs::path(file).extension() == ".pdf"; }
std::string FigureMarkdown(const std::string& f) {
  return IsPdf(f) ? "- [" + f + "](" + f + ")\n" : "![" + f + "](" + f + ")\n\n";
}
std::string FigureHtml(const std::string& f) {
  return IsPdf(f) ? "<p><a href=\"" + Html(f) + "\">" + Html(f) + "</a></p>\n"
                  : "<img src=\"" + Html(f) + "\" alt=\"" + Html(f) + "\">\n";
}

// A video's still (inertial.mp4: inertial.png beside it), its poster; "" when there is none.
std::string PosterOf(const std::string& video, const std::vector<std::string>& stills) {
  const std::string still = fs::path(video).replace_extension(".png").generic_string();
  return std::find(stills.begin(), stills.end(), still) != stills.end() ? still : "";
}

// A run of another scenario: its controller, air and filter where they are
// not the defaults, then its numbers, with no column of the paper's.
std::string OwnNumbersMarkdown(const RunReportParts& p) {
  std::ostringstream md;
  if (!p.newer.empty()) {
    md << "## Controller, air and safety filter\n\n| setting | this run |\n|---|---|\n";
    for (const auto& d : p.newer) md << "| " << d[0] << " | " << d[2] << " |\n";
    md << "\n";
  }
  md << "## This run\n\n| quantity | this run |\n|---|---|\n";
  for (const auto& r : p.rows) md << "| " << r.quantity << " | " << r.run << " |\n";
  return md.str();
}

std::string OwnNumbersHtml(const RunReportParts& p) {
  std::ostringstream h;
  if (!p.newer.empty()) {
    h << "<h2>Controller, air and safety filter</h2>\n<table><tr><th>setting</th><th>this run</th></tr>\n";
    for (const auto& d : p.newer) h << "<tr><td>" << Html(d[0]) << "</td><td>" << Html(d[2]) << "</td></tr>\n";
    h << "</table>\n";
  }
  h << "<h2>This run</h2>\n<table><tr><th>quantity</th><th>this run</th></tr>\n";
  for (const auto& r : p.rows) h << "<tr><td>" << Html(r.quantity) << "</td><td>" << Html(r.run) << "</td></tr>\n";
  h << "</table>\n";
  return h.str();
}

std::string ReportMarkdown(const RunReportParts& p, const std::vector<std::string>& figure_files,
                           const std::vector<std::string>& stills, const std::vector<std::string>& videos) {
  std::ostringstream md;
  md << "# uavform run report: " << p.scene << "\n\n" << p.description << "\n\n";
  md << "Status: **" << p.status << "**";
  if (!p.status_message.empty()) md << " (" << p.status_message << ")";
  if (p.t_stop_s) md << "; simulated to " << Fmt("%.2f", *p.t_stop_s) << " s";
  if (p.wall_time_s) md << " in " << Fmt("%.2f", *p.wall_time_s) << " s";
  md << ".\n\n";
  if (p.paper_scenario) {
    md << SettingsMarkdown(p);
    md << "## This run against the paper\n\nPaper: Zhu & Wu, Drones 2025, 9(6), 439, Section 5.\n\n";
    if (!p.paper_note.empty()) md << "**Note:** " << p.paper_note << "\n\n";
    md << "| quantity | paper | this run | difference |\n|---|---|---|---|\n";
    for (const auto& r : p.rows) md << "| " << r.quantity << " | " << r.paper << " | " << r.run << " | " << r.difference << " |\n";
  } else {
    md << OwnNumbersMarkdown(p);
  }
  md << "\n## Conflict events\n\n" << ConflictsIntro(p) << "\n\n";
  if (!p.conflicts.empty()) {
    md << "| pair | from t (s) | to t (s) | closest (m) |\n|---|---|---|---|\n";
    for (const auto& r : ConflictRows(p)) md << "| " << r[0] << " | " << r[1] << " | " << r[2] << " | " << r[3] << " |\n";
  }
  if (!stills.empty()) {
    md << "\n## 3-D views (Figs. 4 and 5)\n\n";
    for (const auto& st : stills) md << "![" << st << "](" << st << ")\n\n";
  }
  if (!videos.empty()) {
    md << "\n## Videos\n\n";
    for (const auto& v : videos) md << "- [" << v << "](" << v << ")\n";
  }
  md << "\n## Figures\n\n";
  for (const auto& f : figure_files) md << FigureMarkdown(f);
  md << "\n## Reproduce\n\n```sh\n" << p.reproduce << "\n```\n";
  return md.str();
}

std::string ReportHtml(const RunReportParts& p, const std::vector<std::string>& figure_files,
                       const std::vector<std::string>& stills, const std::vector<std::string>& videos) {
  std::ostringstream h;
  h << HtmlHead("uavform: " + p.scene);
  h << "<h1>uavform run report: " << Html(p.scene) << "</h1>\n<p>" << Html(p.description) << "</p>\n";
  h << "<p>Status: <b>" << Html(p.status) << "</b> " << Html(p.status_message) << "</p>\n";
  if (p.paper_scenario) {
    h << SettingsHtml(p);
    h << "<h2>This run against the paper</h2>\n<p>Paper: Zhu &amp; Wu, Drones 2025, 9(6), 439, Section 5.</p>\n";
    if (!p.paper_note.empty()) h << "<p><b>Note:</b> " << Html(p.paper_note) << "</p>\n";
    h << "<table><tr><th>quantity</th><th>paper</th><th>this run</th><th>difference</th></tr>\n";
    for (const auto& r : p.rows) {
      h << "<tr><td>" << Html(r.quantity) << "</td><td>" << Html(r.paper) << "</td><td>" << Html(r.run) << "</td><td>"
        << Html(r.difference) << "</td></tr>\n";
    }
    h << "</table>\n";
  } else {
    h << OwnNumbersHtml(p);
  }
  h << "<h2>Conflict events</h2>\n<p>" << Html(ConflictsIntro(p)) << "</p>\n";
  if (!p.conflicts.empty()) {
    h << "<table><tr><th>pair</th><th>from t (s)</th><th>to t (s)</th><th>closest (m)</th></tr>\n";
    for (const auto& r : ConflictRows(p)) {
      h << "<tr><td>" << Html(r[0]) << "</td><td>" << r[1] << "</td><td>" << r[2] << "</td><td>" << Html(r[3]) << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  if (!stills.empty()) {
    h << "<h2>3-D views (Figs. 4 and 5)</h2>\n";
    for (const auto& st : stills) h << "<img src=\"" << Html(st) << "\" alt=\"" << Html(st) << "\">\n";
  }
  if (!videos.empty()) {
    h << "<h2>Videos</h2>\n";
    for (const auto& v : videos) {
      const std::string poster = PosterOf(v, stills);
      h << "<figure><video controls preload=metadata width=960 "
        << (poster.empty() ? "" : "poster=\"" + Html(poster) + "\" ") << "src=\"" << Html(v)
        << "\"></video><figcaption><a href=\"" << Html(v) << "\">" << Html(v) << "</a></figcaption></figure>\n";
    }
  }
  h << "<h2>Figures</h2>\n";
  for (const auto& f : figure_files) h << FigureHtml(f);
  h << "<h2>Reproduce</h2>\n<pre>" << Html(p.reproduce) << "</pre>\n</html>\n";
  return h.str();
}

// What the comparison of two runs shows.
struct ComparisonParts {
  std::string name_a, name_b, description_a, description_b, status_a, status_b;
  std::string a_dir, b_dir, out_dir;
  std::vector<SettingDifference> diff;
  std::vector<ReportRow> ra, rb;
  bool both_paper = true;  // both flew the paper's scenario: its numbers are a column
};

// The two runs' rows matched by quantity (a scene with its own ς2 has a row
// the other may not): A's order, then B's own; "–" where a run has none.
std::vector<std::array<std::string, 4>> SideBySide(const ComparisonParts& p) {
  std::vector<std::array<std::string, 4>> out;
  auto find = [](const std::vector<ReportRow>& rows, const std::string& q) -> const ReportRow* {
    for (const ReportRow& r : rows) {
      if (r.quantity == q) return &r;
    }
    return nullptr;
  };
  for (const ReportRow& a : p.ra) {
    const ReportRow* b = find(p.rb, a.quantity);
    out.push_back({a.quantity, a.paper, a.run, b ? b->run : "–"});
  }
  for (const ReportRow& b : p.rb) {
    if (!find(p.ra, b.quantity)) out.push_back({b.quantity, b.paper, "–", b.run});
  }
  return out;
}

std::string ComparisonMarkdown(const ComparisonParts& p, const std::vector<std::string>& figure_files) {
  std::ostringstream md;
  md << "# uavform comparison: " << p.name_a << " (A) and " << p.name_b << " (B)\n\n";
  md << "- A: `" << p.a_dir << "`, " << p.description_a << "; status **" << p.status_a << "**\n";
  md << "- B: `" << p.b_dir << "`, " << p.description_b << "; status **" << p.status_b << "**\n\n";
  md << "In the figures A is drawn solid and B dashed.\n\n## Settings that differ\n\n";
  if (p.diff.empty()) {
    md << "None: both runs have the same scene settings.\n\n";
  } else {
    md << "| setting | A | B |\n|---|---|---|\n";
    for (const auto& d : p.diff) md << "| " << d.key << " | " << d.a << " | " << d.b << " |\n";
    md << "\n";
  }
  if (p.both_paper) {
    md << "## Both runs against the paper\n\nPaper: Zhu & Wu, Drones 2025, 9(6), 439, Section 5.\n\n";
    md << "| quantity | paper | A | B |\n|---|---|---|---|\n";
  } else {
    md << "## Both runs\n\n| quantity | A | B |\n|---|---|---|\n";
  }
  for (const auto& [q, paper, a, b] : SideBySide(p)) {
    md << "| " << q << (p.both_paper ? " | " + paper : "") << " | " << a << " | " << b << " |\n";
  }
  md << "\n## Figures\n\n";
  for (const auto& f : figure_files) md << FigureMarkdown(f);
  md << "## Reproduce\n\n```sh\nuavform figures " << p.a_dir << " --compare " << p.b_dir << " --out " << p.out_dir
     << "\n```\n";
  return md.str();
}

std::string ComparisonHtml(const ComparisonParts& p, const std::vector<std::string>& figure_files) {
  std::ostringstream h;
  h << HtmlHead("uavform: " + p.name_a + " and " + p.name_b);
  h << "<h1>uavform comparison: " << Html(p.name_a) << " (A) and " << Html(p.name_b) << " (B)</h1>\n<ul>\n";
  h << "<li>A: <code>" << Html(p.a_dir) << "</code>, " << Html(p.description_a) << "; status <b>" << Html(p.status_a)
    << "</b></li>\n";
  h << "<li>B: <code>" << Html(p.b_dir) << "</code>, " << Html(p.description_b) << "; status <b>" << Html(p.status_b)
    << "</b></li>\n</ul>\n<p>In the figures A is drawn solid and B dashed.</p>\n";
  h << "<h2>Settings that differ</h2>\n";
  if (p.diff.empty()) {
    h << "<p>None: both runs have the same scene settings.</p>\n";
  } else {
    h << "<table><tr><th>setting</th><th>A</th><th>B</th></tr>\n";
    for (const auto& d : p.diff) h << "<tr><td>" << Html(d.key) << "</td><td>" << Html(d.a) << "</td><td>" << Html(d.b) << "</td></tr>\n";
    h << "</table>\n";
  }
  if (p.both_paper) {
    h << "<h2>Both runs against the paper</h2>\n<p>Paper: Zhu &amp; Wu, Drones 2025, 9(6), 439, Section 5.</p>\n";
    h << "<table><tr><th>quantity</th><th>paper</th><th>A</th><th>B</th></tr>\n";
  } else {
    h << "<h2>Both runs</h2>\n<table><tr><th>quantity</th><th>A</th><th>B</th></tr>\n";
  }
  for (const auto& [q, paper, a, b] : SideBySide(p)) {
    h << "<tr><td>" << Html(q) << "</td>" << (p.both_paper ? "<td>" + Html(paper) + "</td>" : "") << "<td>" << Html(a)
      << "</td><td>" << Html(b) << "</td></tr>\n";
  }
  h << "</table>\n<h2>Figures</h2>\n";
  for (const auto& f : figure_files) h << FigureHtml(f);
  h << "<h2>Reproduce</h2>\n<pre>uavform figures " << Html(p.a_dir) << " --compare " << Html(p.b_dir) << " --out "
    << Html(p.out_dir) << "</pre>\n</html>\n";
  return h.str();
}

}  // namespace

std::vector<ReportRow> CompareWithPaper(const run::RunData& run) { return RowsAgainstPaper(SummaryOf(run), run); }

bool IsPaperScenario(const run::RunData& run) {
  // A run folder written before summary.json recorded the slots is judged
  // by its UAVs and starts.
  if (run.uavs.size() != 7 || (!run.slots_m.empty() && run.slots_m.size() != 6)) return false;
  for (const auto& paper_uav : kPaperStarts) {
    const std::string id = paper_uav.first;
    const auto u = std::find_if(run.uavs.begin(), run.uavs.end(), [&](const run::UavTrack& t) { return t.id == id; });
    if (u == run.uavs.end() || u->samples.empty() ||
        (u->samples.front().position_m - paper_uav.second).norm() > kSameScenarioTolM) {
      return false;
    }
  }
  for (size_t k = 0; k < run.slots_m.size(); ++k) {
    if ((run.slots_m[k] - kPaperSlots[k]).norm() > kSameScenarioTolM) return false;
  }
  return true;
}

void WriteReport(const run::RunData& run, const fs::path& dir, const std::vector<std::string>& figure_files,
                 const std::vector<std::string>& stills, const std::vector<std::string>& videos) {
  const RunReportParts parts = PartsOf(run);
  io::WriteFileAtomic(dir / "report.md", ReportMarkdown(parts, figure_files, stills, videos), "WriteReport()");
  io::WriteFileAtomic(dir / "report.html", ReportHtml(parts, figure_files, stills, videos), "WriteReport()");
}

std::vector<SettingDifference> DifferingSettings(const run::RunData& a, const run::RunData& b) {
  return SettingsDiff(SummaryOf(a), SummaryOf(b));
}

void WriteComparisonReport(const run::RunData& a, const fs::path& a_dir, const run::RunData& b,
                           const fs::path& b_dir, const fs::path& dir, const std::vector<std::string>& figure_files) {
  const run::RunSummary sa = SummaryOf(a), sb = SummaryOf(b);
  const ComparisonParts p{sa.scene.value_or(a.scene), sb.scene.value_or(b.scene), sa.description.value_or(""),
                          sb.description.value_or(""), StatusText(sa), StatusText(sb), a_dir.string(), b_dir.string(),
                          dir.string(), SettingsDiff(sa, sb), RowsAgainstPaper(sa, a), RowsAgainstPaper(sb, b),
                          IsPaperScenario(a) && IsPaperScenario(b)};
  io::WriteFileAtomic(dir / "compare.md", ComparisonMarkdown(p, figure_files), "WriteComparisonReport()");
  io::WriteFileAtomic(dir / "compare.html", ComparisonHtml(p, figure_files), "WriteComparisonReport()");
}

}  // namespace uavform::figures
