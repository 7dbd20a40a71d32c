#include "figures/figure_data.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <functional>
#include <cmath>
#include <limits>

#include "image/palette.hpp"

namespace uavform::figures {
namespace {

using run::RunData;
using run::TrackSample;
using run::UavTrack;

constexpr double kDeg = 180.0 / M_PI;

std::string LabelOf(const UavTrack& u) { return u.leader ? u.id + " (leader)" : u.id + " (slot " + std::to_string(u.slot) + ")"; }

Eigen::Vector3d Relative(const RunData& run, const TrackSample& s) { return run::RelativePosition(run, s.position_m, s.t_s); }

Series Make(const RunData& run, size_t i, const std::function<double(const TrackSample&)>& f) {
  Series s;
  s.label = LabelOf(run.uavs[i]);
  s.color = image::UavColors(run.leader_flags())[i];
  for (const auto& x : run.uavs[i].samples) {
    s.x.push_back(x.t_s);
    s.y.push_back(f(x));
  }
  return s;
}

const Eigen::Vector3f kAxisColors[3] = {{0.122f, 0.467f, 0.706f}, {1.0f, 0.498f, 0.055f}, {0.173f, 0.627f, 0.173f}};
const char* kAxisNames[3] = {"x", "y", "z"};

}  // namespace

RunLimits ReadLimits(const RunData& run) {
  RunLimits l;
  if (!run.summary) return l;
  const run::InputLimitsSummary& il = run.summary->input_limits;
  l.thrust_min_N = il.thrust_min_N;
  l.thrust_max_N = il.thrust_max_N;
  l.alpha_min_deg = il.alpha_min_deg;
  l.alpha_max_deg = il.alpha_max_deg;
  l.bank_max_deg = il.bank_max_deg;
  l.trim_thrust_N = run.summary->trim.thrust_N;
  l.trim_alpha_deg = run.summary->trim.alpha_deg;
  return l;
}

void SeparationSeries(const RunData& run, std::vector<double>& t, std::vector<double>& d) {
  t.clear();
  d.clear();
  const size_t n = run.uavs.front().samples.size();
  for (size_t k = 0; k < n; ++k) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < run.uavs.size(); ++i) {
      for (size_t j = i + 1; j < run.uavs.size(); ++j) {
        if (k >= run.uavs[i].samples.size() || k >= run.uavs[j].samples.size()) continue;
        best = std::min(best, (run.uavs[i].samples[k].position_m - run.uavs[j].samples[k].position_m).norm());
      }
    }
    t.push_back(run.uavs.front().samples[k].t_s);
    d.push_back(best);
  }
}

namespace {

// The inputs T, alpha or sigma (which = 0, 1, 2) of the leader or the
// followers, with the limits and the trim.
Panel InputPanel(const RunData& run, const RunLimits& lim, int which, bool leader_only) {
  Panel p;
  const char* labels[3] = {"T (N)", "#ga (deg)", "#gs (deg)"};
  p.y_label = labels[which];
  for (size_t i = 0; i < run.uavs.size(); ++i) {
    if (run.uavs[i].leader != leader_only) continue;
    p.series.push_back(Make(run, i, [&](const TrackSample& s) {
      return which == 0 ? s.thrust_N : (which == 1 ? s.alpha_rad * kDeg : s.sigma_rad * kDeg);
    }));
  }
  const Eigen::Vector3f limit_c(0.75f, 0.2f, 0.2f), trim_c(0.35f, 0.35f, 0.35f);
  if (which == 0) {
    if (lim.thrust_min_N) p.refs.push_back({false, *lim.thrust_min_N, "limit", limit_c, LineStyle::kDashed});
    if (lim.thrust_max_N) p.refs.push_back({false, *lim.thrust_max_N, "limit", limit_c, LineStyle::kDashed});
    if (lim.trim_thrust_N) p.refs.push_back({false, *lim.trim_thrust_N, "trim", trim_c, LineStyle::kDotted});
  } else if (which == 1) {
    if (lim.alpha_min_deg) p.refs.push_back({false, *lim.alpha_min_deg, "limit", limit_c, LineStyle::kDashed});
    if (lim.alpha_max_deg) p.refs.push_back({false, *lim.alpha_max_deg, "limit", limit_c, LineStyle::kDashed});
    if (lim.trim_alpha_deg) p.refs.push_back({false, *lim.trim_alpha_deg, "trim", trim_c, LineStyle::kDotted});
  } else {
    if (lim.bank_max_deg) {
      p.refs.push_back({false, *lim.bank_max_deg, "limit", limit_c, LineStyle::kDashed});
      p.refs.push_back({false, -*lim.bank_max_deg, "limit", limit_c, LineStyle::kDashed});
    }
    p.refs.push_back({false, 0.0, "trim", trim_c, LineStyle::kDotted});
  }
  return p;
}

// Fig. 3: w per axis, log scale, with varsigma_2 and the convergence time.
void AddW(const RunData& run, std::vector<Figure>& figs) {
  if (!run.w_t_s.empty()) {
    Figure f{"fig03_w", "Formation deviation w (Fig. 3)", "t (s)", {}};
    Panel p;
    p.y_label = "w (m#u2#d)";
    p.log_y = true;
    for (int a = 0; a < 3; ++a) {
      Series s;
      s.label = std::string("w#d") + kAxisNames[a] + "#u";
      s.color = kAxisColors[a];
      s.x = run.w_t_s;
      for (const auto& w : run.w_m2) s.y.push_back(w[a]);
      p.series.push_back(s);
    }
    p.refs.push_back({false, run.converged_w_m2, "ς#d2#u", {0.3f, 0.3f, 0.3f}, LineStyle::kDashed});
    if (run.t_converged_s) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "t = %.2f s", *run.t_converged_s);
      p.refs.push_back({true, *run.t_converged_s, buf, {0.3f, 0.3f, 0.3f}, LineStyle::kDotted});
    }
    f.panels.push_back(p);
    figs.push_back(f);
  }

}

// Fig. 6: the leader in the relative frame.
void AddLeaderPosition(const RunData& run, std::vector<Figure>& figs) {
  const int li = run.leader_index();
  {
    Figure f{"fig06_leader_position", "Leader in the relative-motion frame (Fig. 6)", "t (s)", {}};
    for (int a = 0; a < 3; ++a) {
      Panel p;
      p.y_label = std::string(kAxisNames[a]) + " (m)";
      p.series.push_back(Make(run, li, [&](const TrackSample& s) { return Relative(run, s)[a]; }));
      f.panels.push_back(p);
    }
    f.legend = false;
    figs.push_back(f);
  }
}

// Fig. 7: the followers in the relative frame.
void AddFollowersPosition(const RunData& run, std::vector<Figure>& figs) {
  {
    Figure f{"fig07_followers_position", "Followers in the relative-motion frame (Fig. 7)", "t (s)", {}};
    for (int a = 0; a < 3; ++a) {
      Panel p;
      p.y_label = std::string(kAxisNames[a]) + " (m)";
      for (size_t i = 0; i < run.uavs.size(); ++i) {
        if (!run.uavs[i].leader) p.series.push_back(Make(run, i, [&](const TrackSample& s) { return Relative(run, s)[a]; }));
      }
      f.panels.push_back(p);
    }
    figs.push_back(f);
  }
}

// Figs. 8-11: the inputs.
void AddInputs(const RunData& run, std::vector<Figure>& figs) {
  const RunLimits lim = ReadLimits(run);
  {
    Figure f{"fig08_leader_inputs", "Leader's inputs (Fig. 8)", "t (s)", {}};
    for (int w = 0; w < 3; ++w) f.panels.push_back(InputPanel(run, lim, w, true));
    f.legend = false;
    figs.push_back(f);
  }
  const char* names[3] = {"fig09_followers_thrust", "fig10_followers_alpha", "fig11_followers_bank"};
  const char* titles[3] = {"Followers' thrust (Fig. 9)", "Followers' angle of attack (Fig. 10)",
                           "Followers' bank angle (Fig. 11)"};
  for (int w = 0; w < 3; ++w) {
    Figure f{names[w], titles[w], "t (s)", {InputPanel(run, lim, w, false)}};
    figs.push_back(f);
  }
}

// The smallest distance between any two UAVs against time, as one series.
Series MinSeparation(const RunData& run) {
  Series s;
  s.label = "min over pairs";
  s.color = {0.2f, 0.2f, 0.25f};
  SeparationSeries(run, s.x, s.y);
  return s;
}

// The smallest distance between any two UAVs, its minimum marked.
void AddSeparation(const RunData& run, std::vector<Figure>& figs) {
  if (run.uavs.size() >= 2) {
    Figure f{"separation", "Smallest distance between any two UAVs", "t (s)", {}};
    Panel p;
    p.y_label = "separation (m)";
    const Series s = MinSeparation(run);
    const size_t k = std::min_element(s.y.begin(), s.y.end()) - s.y.begin();
    char buf[64];
    std::snprintf(buf, sizeof buf, "min %.2f m at t = %.2f s", s.y[k], s.x[k]);
    p.refs.push_back({false, s.y[k], buf, {0.75f, 0.2f, 0.2f}, LineStyle::kDashed});
    p.refs.push_back({true, s.x[k], "", {0.75f, 0.2f, 0.2f}, LineStyle::kDotted});
    p.series.push_back(s);
    f.panels.push_back(p);
    figs.push_back(f);
  }
}

// Algorithm 1 iterations per call (a baseline's run has none: a flat 0).
void AddPiIterations(const RunData& run, std::vector<Figure>& figs) {
  if (!run.pi_iterations.empty() && CallsAlgorithm1(run)) {
    Figure f{"pi_iterations", "Algorithm 1 iterations per call", "t (s)", {}};
    Panel p;
    p.y_label = "iterations";
    Series s;
    s.label = "iterations";
    s.color = {0.122f, 0.467f, 0.706f};
    s.x = run.w_t_s;
    for (int it : run.pi_iterations) s.y.push_back(it);
    p.series.push_back(s);
    f.panels.push_back(p);
    f.legend = false;
    figs.push_back(f);
  }
}

// The leader's dV: raw, limited and achieved over the ground.
void AddVelocityTracking(const RunData& run, std::vector<Figure>& figs) {
  const int li = run.leader_index();
  if (run.has_dv) {
    Figure f{"velocity_tracking", "Leader's velocity change: commanded and achieved", "t (s)", {}};
    const auto& track = run.uavs[li];
    double cmd_max = 0;
    for (const auto& s : track.samples) cmd_max = std::max(cmd_max, s.dv_cmd_mps.cwiseAbs().maxCoeff());
    for (int a = 0; a < 3; ++a) {
      Panel p;
      p.y_label = std::string("#gDV#d") + kAxisNames[a] + "#u (m/s)";
      const std::string controller = CallsAlgorithm1(run) ? "Algorithm 1" : run.summary->controller_kind.value_or("controller");
      Series raw{controller + " (raw)", {0.6f, 0.6f, 0.65f}, LineStyle::kDotted, false, {}, {}};
      Series cmd{"after the limiter", {0.839f, 0.153f, 0.157f}, LineStyle::kDashed, false, {}, {}};
      Series got{"achieved", {0.13f, 0.13f, 0.15f}, LineStyle::kSolid, false, {}, {}};
      for (const auto& s : track.samples) {
        const Eigen::Vector3d v = s.V_mps * Eigen::Vector3d(std::cos(s.gamma_rad) * std::cos(s.psi_rad),
                                                            std::cos(s.gamma_rad) * std::sin(s.psi_rad), std::sin(s.gamma_rad));
        raw.x.push_back(s.t_s);
        raw.y.push_back(s.dv_raw_mps[a]);
        cmd.x.push_back(s.t_s);
        cmd.y.push_back(s.dv_cmd_mps[a]);
        got.x.push_back(s.t_s);
        got.y.push_back((v + s.wind_mps - run.relative_velocity_mps)[a]);  // over the ground
      }
      p.series = {raw, cmd, got};
      const double r = std::max(1.0, 1.6 * cmd_max);
      p.y_range = std::make_pair(-r, r);  // the raw command runs off the scale early on
      f.panels.push_back(p);
    }
    figs.push_back(f);
  }
}

// Paths in the relative frame, starts, slots and assignment lines.
void AddTopView(const RunData& run, std::vector<Figure>& figs) {
  const int li = run.leader_index();
  {
    Figure f{"top_view", "Top view, relative frame: \u25CB start, \u25CF end, \u25A1 slot at the end", "x (m)", {}};
    Panel p;
    p.y_label = "y (m)";
    p.equal_aspect = true;
    const TrackSample& l0 = run.uavs[li].samples.front();
    const Eigen::Vector3d lrel0 = Relative(run, l0);
    const Eigen::Vector3d lrel_end = Relative(run, run.uavs[li].samples.back());
    const std::vector<Eigen::Vector3f> colors = image::UavColors(run.leader_flags());
    for (size_t i = 0; i < run.uavs.size(); ++i) {
      const auto& u = run.uavs[i];
      Series path;
      path.label = LabelOf(u);
      path.color = colors[i];
      for (const auto& s : u.samples) {
        const Eigen::Vector3d r = Relative(run, s);
        path.x.push_back(r.x());
        path.y.push_back(r.y());
      }
      p.series.push_back(path);
      Series start{"", path.color, LineStyle::kSolid, true, {path.x.front()}, {path.y.front()}};
      start.symbol = "\u25CB";
      start.symbol_scale = 0.9;
      Series end{"", path.color, LineStyle::kSolid, true, {path.x.back()}, {path.y.back()}};
      end.symbol = "\u25CF";
      end.symbol_scale = 0.6;
      p.series.push_back(start);
      p.series.push_back(end);
      if (!u.leader && u.slot >= 1 && u.slot <= static_cast<int>(run.slots_m.size())) {
        const Eigen::Vector3d slot = lrel0 + run.slots_m[u.slot - 1];
        Series line{"", path.color, LineStyle::kDashed, false, {path.x.front(), slot.x()}, {path.y.front(), slot.y()}};
        p.series.push_back(line);
        // The slot where it is at the end: about the leader's last position.
        const Eigen::Vector3d at_end = lrel_end + run.slots_m[u.slot - 1];
        Series target{"", path.color, LineStyle::kSolid, true, {at_end.x()}, {at_end.y()}};
        target.symbol = "\u25A1";  // an open square: a follower in its slot is a dot inside it
        target.symbol_scale = 1.5;
        p.series.push_back(target);
      }
    }
    f.panels.push_back(p);
    figs.push_back(f);
  }
}

// The air's velocity at each UAV (trajectory.csv wind_*), when there is any.
void AddWind(const RunData& run, std::vector<Figure>& figs) {
  bool any = false;
  for (const auto& u : run.uavs) {
    for (const auto& s : u.samples) any = any || !s.wind_mps.isZero(0.0);
  }
  if (!run.has_wind || !any) return;
  Figure f{"wind", "Wind at each UAV: steady, shear, turbulence and gusts", "t (s)", {}};
  for (int a = 0; a < 3; ++a) {
    Panel p;
    p.y_label = std::string("W#d") + kAxisNames[a] + "#u (m/s)";
    for (size_t i = 0; i < run.uavs.size(); ++i) p.series.push_back(Make(run, i, [&](const TrackSample& s) { return s.wind_mps[a]; }));
    f.panels.push_back(p);
  }
  figs.push_back(f);
}

// What the safety filter did: how far it moved each UAV's command, and the
// smallest separation against its distance D.
void AddSafety(const RunData& run, std::vector<Figure>& figs) {
  if (!run.has_safety || !run.summary || !run.summary->safety.enabled.value_or(false)) return;
  Figure f{"safety", "Safety filter: its change of each command, and the separation it keeps", "t (s)", {}};
  Panel change;
  change.y_label = "|#gDV change| (m/s)";
  for (size_t i = 0; i < run.uavs.size(); ++i) change.series.push_back(Make(run, i, [](const TrackSample& s) { return s.safety_change_mps; }));
  f.panels.push_back(change);
  Panel sep;
  sep.y_label = "separation (m)";
  sep.series.push_back(MinSeparation(run));
  char buf[64];
  std::snprintf(buf, sizeof buf, "D = %g m", run.conflict_distance_m);
  sep.refs.push_back({false, run.conflict_distance_m, buf, {0.75f, 0.2f, 0.2f}, LineStyle::kDashed});
  f.panels.push_back(sep);
  figs.push_back(f);
}

}  // namespace

std::vector<ConflictEvent> ConflictEvents(const RunData& run) {
  std::vector<ConflictEvent> events;
  const size_t n = run.uavs.size();
  if (n < 2) return events;
  const size_t samples = run.uavs.front().samples.size();
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      std::optional<ConflictEvent> open;
      for (size_t k = 0; k < samples; ++k) {
        const TrackSample &a = run.uavs[i].samples[k], &b = run.uavs[j].samples[k];
        const double d = (a.position_m - b.position_m).norm();
        if (d < run.conflict_distance_m) {
          if (!open) open = ConflictEvent{run.uavs[i].id, run.uavs[j].id, a.t_s, a.t_s, d, a.t_s};
          open->end_s = a.t_s;
          if (d < open->closest_m) open->closest_m = d, open->closest_t_s = a.t_s;
        } else if (open) {
          events.push_back(*open);
          open.reset();
        }
      }
      if (open) events.push_back(*open);
    }
  }
  std::stable_sort(events.begin(), events.end(), [](const ConflictEvent& x, const ConflictEvent& y) { return x.start_s < y.start_s; });
  return events;
}

bool CallsAlgorithm1(const RunData& run) {
  if (!run.summary) return true;
  const run::RunSummary& s = *run.summary;
  return s.sng_calls.value_or(1) != 0 && s.controller_kind.value_or("sng") == "sng";
}

std::vector<Figure> BuildFigures(const RunData& run) {
  std::vector<Figure> figs;
  AddW(run, figs);
  AddLeaderPosition(run, figs);
  AddFollowersPosition(run, figs);
  AddInputs(run, figs);
  AddSeparation(run, figs);
  AddPiIterations(run, figs);
  AddVelocityTracking(run, figs);
  AddTopView(run, figs);
  AddWind(run, figs);
  AddSafety(run, figs);
  return figs;
}

std::vector<Figure> OverlayFigures(const std::vector<Figure>& a, const std::vector<Figure>& b) {
  std::vector<Figure> out;
  for (const Figure& fa : a) {
    const auto it = std::find_if(b.begin(), b.end(), [&](const Figure& f) { return f.name == fa.name; });
    if (it == b.end() || it->panels.size() != fa.panels.size()) continue;
    Figure f = fa;
    f.name += "_compare";
    f.title += " - A solid, B dashed";
    for (size_t p = 0; p < f.panels.size(); ++p) {
      for (auto& s : f.panels[p].series) {
        if (!s.label.empty()) s.label += " (A)";
      }
      for (Series s : it->panels[p].series) {
        if (!s.label.empty()) s.label += " (B)";
        s.style = LineStyle::kDashed;
        f.panels[p].series.push_back(s);
      }
    }
    out.push_back(f);
  }
  return out;
}

}  // namespace uavform::figures
