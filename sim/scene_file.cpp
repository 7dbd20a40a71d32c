#include "sim/scene_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "sim/assignment.hpp"
#include "sim/units.hpp"

namespace uavform {
namespace {

std::string Describe(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

const char* TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

int LineOf(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

// Reads the keys of one table, remembering which were used, so that the
// unknown ones can be reported.
class TableReader {
 public:
  TableReader(const std::string& file, const toml::table* table, std::string path, int fallback_line)
      : file_(file), table_(table), path_(std::move(path)), line_(table && table->source().begin.line
                                                                       ? LineOf(*table)
                                                                       : fallback_line) {}

  [[noreturn]] void Fail(const std::string& key, int line, const std::string& reason) const {
    throw SceneError(file_, line, Qualified(key), reason);
  }
  [[noreturn]] void FailAt(const std::string& key, const std::string& reason) const {
    const toml::node* n = Node(key);
    Fail(key, n ? LineOf(*n) : line_, reason);
  }

  std::string Qualified(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  int line() const { return line_; }

  const toml::node* Node(const std::string& key) const { return table_ ? table_->get(key) : nullptr; }

  const toml::node* Use(const std::string& key) {
    used_.insert(key);
    return Node(key);
  }

  double Number(const std::string& key, double fallback) {
    const toml::node* n = Use(key);
    if (!n) return fallback;
    return AsNumber(*n, key);
  }

  double Required(const std::string& key) {
    const toml::node* n = Use(key);
    if (!n) Fail(key, line_, "missing required key");
    return AsNumber(*n, key);
  }

  double AsNumber(const toml::node& n, const std::string& key) const {
    if (!n.is_number()) Fail(key, LineOf(n), std::string("expected a number, got ") + TypeName(n));
    const double v = *n.value<double>();
    if (!std::isfinite(v)) Fail(key, LineOf(n), "must be finite, got " + Describe(v));
    return v;
  }

  int Integer(const std::string& key, int fallback) {
    const toml::node* n = Use(key);
    if (!n) return fallback;
    if (!n->is_integer()) Fail(key, LineOf(*n), std::string("expected an integer, got ") + TypeName(*n));
    return static_cast<int>(*n->value<int64_t>());
  }

  std::string String(const std::string& key, const std::string& fallback) {
    const toml::node* n = Use(key);
    if (!n) return fallback;
    if (!n->is_string()) Fail(key, LineOf(*n), std::string("expected a string, got ") + TypeName(*n));
    return *n->value<std::string>();
  }

  Eigen::Vector3d Vec3(const std::string& key, const Eigen::Vector3d& fallback) {
    const toml::node* n = Use(key);
    if (!n) return fallback;
    return AsVec3(*n, key);
  }

  Eigen::Vector3d AsVec3(const toml::node& n, const std::string& key) const {
    const toml::array* a = n.as_array();
    if (!a || a->size() != 3) {
      Fail(key, LineOf(n), std::string("expected an array of 3 numbers, got ") +
                               (a ? "an array of " + std::to_string(a->size()) : std::string(TypeName(n))));
    }
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = AsNumber(*a->get(i), key + "[" + std::to_string(i) + "]");
    return v;
  }

  // Range checks report the key's own line.
  double Positive(const std::string& key, double v) const {
    if (!(v > 0)) FailAt(key, "must be positive, got " + Describe(v));
    return v;
  }
  double NonNegative(const std::string& key, double v) const {
    if (!(v >= 0)) FailAt(key, "must not be negative, got " + Describe(v));
    return v;
  }
  double InRange(const std::string& key, double v, double lo, double hi) const {
    if (!(v >= lo && v <= hi)) {
      FailAt(key, "must be in [" + Describe(lo) + ", " + Describe(hi) + "], got " + Describe(v));
    }
    return v;
  }
  Eigen::Vector3d PositiveVec(const std::string& key, const Eigen::Vector3d& v) const {
    for (int i = 0; i < 3; ++i) {
      if (!(v[i] > 0)) FailAt(key, "every component must be positive, got " + Describe(v[i]));
    }
    return v;
  }
  Eigen::Vector3d NonNegativeVec(const std::string& key, const Eigen::Vector3d& v) const {
    for (int i = 0; i < 3; ++i) {
      if (!(v[i] >= 0)) FailAt(key, "no component may be negative, got " + Describe(v[i]));
    }
    return v;
  }

  // Reports the first key of this table that nobody read.
  void Finish() const {
    if (!table_) return;
    for (auto&& [k, node] : *table_) {
      const std::string key(k.str());
      if (!used_.count(key)) Fail(key, LineOf(node), "unknown key");
    }
  }

  TableReader Sub(const std::string& key) {
    const toml::node* n = Use(key);
    if (n && !n->is_table()) Fail(key, LineOf(*n), std::string("expected a table, got ") + TypeName(*n));
    return TableReader(file_, n ? n->as_table() : nullptr, Qualified(key), line_);
  }

  const toml::table* table() const { return table_; }

 private:
  std::string file_;
  const toml::table* table_;
  std::string path_;
  int line_;
  std::set<std::string> used_;
};

Scenario ReadScene(const toml::table& root, const std::string& file, const std::string& default_name) {
  Scenario s;
  TableReader top(file, &root, "", 1);
  s.name = top.String("name", default_name);
  if (s.name.empty() || s.name.find_first_of("/\\") != std::string::npos) {
    top.FailAt("name", "must be a non-empty name without path separators (it names the output folder)");
  }
  s.description = top.String("description", "");

  {
    TableReader t = top.Sub("simulation");
    s.t_end_s = t.InRange("t_end_s", t.Number("t_end_s", s.t_end_s), 1e-3, 1e5);
    s.control_rate_hz = t.InRange("control_rate_hz", t.Number("control_rate_hz", s.control_rate_hz), 0.1, 1e4);
    s.output_rate_hz = t.InRange("output_rate_hz", t.Number("output_rate_hz", s.output_rate_hz), 0.1, 1e4);
    s.rtol = t.InRange("rtol", t.Number("rtol", s.rtol), 1e-12, 1e-2);
    s.v_min_mps = t.NonNegative("v_min_mps", t.Number("v_min_mps", s.v_min_mps));
    s.gamma_max_rad = DegToRad(t.InRange("gamma_max_deg", t.Number("gamma_max_deg", RadToDeg(s.gamma_max_rad)), 1.0, 89.0));
    t.Finish();
  }
  {
    TableReader t = top.Sub("airframe");
    Airframe& a = s.airframe;
    a.mass_kg = t.Positive("mass_kg", t.Number("mass_kg", a.mass_kg));
    a.wing_area_m2 = t.Positive("wing_area_m2", t.Number("wing_area_m2", a.wing_area_m2));
    a.length_m = t.Positive("length_m", t.Number("length_m", a.length_m));
    a.semi_span_m = t.Positive("semi_span_m", t.Number("semi_span_m", a.semi_span_m));
    a.cg_fraction = t.InRange("cg_fraction", t.Number("cg_fraction", a.cg_fraction), 0.0, 1.0);
    a.cl0 = t.Number("cl0", a.cl0);
    a.cl_alpha_per_rad = t.Positive("cl_alpha_per_rad", t.Number("cl_alpha_per_rad", a.cl_alpha_per_rad));
    a.cd0 = t.NonNegative("cd0", t.Number("cd0", a.cd0));
    a.k_induced = t.NonNegative("k_induced", t.Number("k_induced", a.k_induced));
    t.Finish();
  }
  {
    TableReader t = top.Sub("flight");
    s.cruise_velocity_mps = t.Vec3("cruise_velocity_mps", s.cruise_velocity_mps);
    if (s.cruise_velocity_mps.z() != 0.0) t.FailAt("cruise_velocity_mps", "the baseline motion must be level (z = 0)");
    if (!(s.cruise_velocity_mps.norm() > 0)) t.FailAt("cruise_velocity_mps", "the cruise speed must be positive");
    s.altitude_m = t.InRange("altitude_m", t.Number("altitude_m", s.altitude_m), -500.0, 10000.0);
    s.gravity_mps2 = t.Positive("gravity_mps2", t.Number("gravity_mps2", s.gravity_mps2));
    s.relative_origin_m = t.Vec3("relative_origin_m", s.relative_origin_m);
    t.Finish();
  }
  {
    TableReader t = top.Sub("game");
    GameWeights& g = s.weights;
    g.q_leader = t.PositiveVec("q_leader", t.Vec3("q_leader", g.q_leader));
    g.r_leader = t.PositiveVec("r_leader", t.Vec3("r_leader", g.r_leader));
    g.q_follower = t.PositiveVec("q_follower", t.Vec3("q_follower", g.q_follower));
    g.r_follower = t.PositiveVec("r_follower", t.Vec3("r_follower", g.r_follower));
    g.c = t.NonNegativeVec("c", t.Vec3("c", g.c));
    g.d = t.NonNegativeVec("d", t.Vec3("d", g.d));
    s.weight_scale = t.Positive("weight_scale", t.Number("weight_scale", s.weight_scale));
    s.sng.chi0 = t.Vec3("chi0", s.sng.chi0);
    for (int i = 0; i < 3; ++i) {
      if (s.sng.chi0[i] == 0.0) t.FailAt("chi0", "no component may be zero (its sign selects the stabilising root)");
    }
    s.sng.tolerance = t.Positive("tolerance", t.Number("tolerance", s.sng.tolerance));
    s.sng.max_iterations = t.Integer("max_iterations", s.sng.max_iterations);
    if (s.sng.max_iterations < 1 || s.sng.max_iterations > 1000000) {
      t.FailAt("max_iterations", "must be in [1, 1000000], got " + std::to_string(s.sng.max_iterations));
    }
    s.converged_w_m2 = t.Positive("converged_w_m2", t.Number("converged_w_m2", s.converged_w_m2));
    t.Finish();
  }
  {
    TableReader t = top.Sub("limiter");
    const std::string kind = t.String("kind", ToString(s.limiter.kind));
    if (kind == "none") s.limiter.kind = LimiterKind::kNone;
    else if (kind == "clamp") s.limiter.kind = LimiterKind::kClamp;
    else if (kind == "tanh") s.limiter.kind = LimiterKind::kTanh;
    else t.FailAt("kind", "must be \"none\", \"clamp\" or \"tanh\", got \"" + kind + "\"");
    s.limiter.dv_max_mps = t.Positive("dv_max_mps", t.Number("dv_max_mps", s.limiter.dv_max_mps));
    t.Finish();
  }
  {
    TableReader t = top.Sub("autopilot");
    s.gains.kp = t.NonNegativeVec("kp", t.Vec3("kp", s.gains.kp));
    s.gains.kd = t.NonNegativeVec("kd", t.Vec3("kd", s.gains.kd));
    const Eigen::Vector3d tau = t.PositiveVec(
        "actuator_tau_s", t.Vec3("actuator_tau_s", Eigen::Vector3d(s.lag.thrust_s, s.lag.alpha_s, s.lag.sigma_s)));
    s.lag = {tau[0], tau[1], tau[2]};
    InputLimits& l = s.limits;
    l.thrust_min_N = t.NonNegative("thrust_min_N", t.Number("thrust_min_N", l.thrust_min_N));
    l.thrust_max_N = t.Number("thrust_max_N", l.thrust_max_N);
    if (!(l.thrust_max_N > l.thrust_min_N)) t.FailAt("thrust_max_N", "must exceed thrust_min_N");
    l.alpha_min_rad = DegToRad(t.InRange("alpha_min_deg", t.Number("alpha_min_deg", RadToDeg(l.alpha_min_rad)), -90, 90));
    l.alpha_max_rad = DegToRad(t.InRange("alpha_max_deg", t.Number("alpha_max_deg", RadToDeg(l.alpha_max_rad)), -90, 90));
    if (!(l.alpha_max_rad > l.alpha_min_rad)) t.FailAt("alpha_max_deg", "must exceed alpha_min_deg");
    l.sigma_max_rad = DegToRad(t.InRange("bank_max_deg", t.Number("bank_max_deg", RadToDeg(l.sigma_max_rad)), 0.1, 89));
    t.Finish();
  }

  // [formation] before [assignment], which refers to slot numbers.
  {
    TableReader t = top.Sub("formation");
    const toml::node* n = t.Use("slots_m");
    if (!n) t.Fail("slots_m", t.line(), "missing required key");
    const toml::array* a = n->as_array();
    if (!a) t.Fail("slots_m", LineOf(*n), std::string("expected an array of [x, y, z] offsets, got ") + TypeName(*n));
    for (size_t i = 0; i < a->size(); ++i) {
      s.slots_m.push_back(t.AsVec3(*a->get(i), "slots_m[" + std::to_string(i) + "]"));
    }
    t.Finish();
  }

  // [[uav]]
  {
    const toml::node* n = top.Use("uav");
    if (!n) top.Fail("uav", 1, "missing required array of tables [[uav]]");
    const toml::array* a = n->as_array();
    if (!a || !a->is_array_of_tables()) top.Fail("uav", LineOf(*n), "expected an array of tables [[uav]]");
    std::map<std::string, int> first_line;
    for (size_t i = 0; i < a->size(); ++i) {
      const toml::table* ut = a->get(i)->as_table();
      TableReader t(file, ut, "uav[" + std::to_string(i) + "]", LineOf(*a->get(i)));
      UavSpec u;
      const toml::node* idn = t.Use("id");
      if (!idn) t.Fail("id", t.line(), "missing required key");
      if (!idn->is_string() || idn->value<std::string>()->empty()) {
        t.Fail("id", LineOf(*idn), std::string("expected a non-empty string, got ") + TypeName(*idn));
      }
      u.id = *idn->value<std::string>();
      if (u.id.find_first_of(",\"\n") != std::string::npos) t.Fail("id", LineOf(*idn), "must not contain commas, quotes or newlines");
      if (auto it = first_line.find(u.id); it != first_line.end()) {
        t.Fail("id", LineOf(*idn), "duplicate id \"" + u.id + "\" (first used on line " + std::to_string(it->second) + ")");
      }
      first_line[u.id] = LineOf(*idn);
      const toml::node* pn = t.Use("position_m");
      if (!pn) t.Fail("position_m", t.line(), "missing required key");
      u.position_m = t.AsVec3(*pn, "position_m");
      if (t.Node("speed_mps")) u.speed_mps = t.Positive("speed_mps", t.Number("speed_mps", 0));
      if (t.Node("gamma_deg")) u.gamma_rad = DegToRad(t.InRange("gamma_deg", t.Number("gamma_deg", 0), -80, 80));
      if (t.Node("heading_deg")) u.psi_rad = DegToRad(t.Number("heading_deg", 0));
      t.Finish();
      s.uavs.push_back(u);
    }
    if (s.uavs.size() < 2) top.Fail("uav", LineOf(*n), "a formation needs at least two UAVs, got " + std::to_string(s.uavs.size()));
    const int followers = static_cast<int>(s.uavs.size()) - 1;
    if (static_cast<int>(s.slots_m.size()) < followers) {
      TableReader f = top.Sub("formation");
      f.FailAt("slots_m", "has " + std::to_string(s.slots_m.size()) + " slots for " + std::to_string(followers) +
                              " followers; every follower needs a slot");
    }
    const Eigen::Vector3d k = LeaderGainK(s.weights, followers);
    if (!(k.minCoeff() > 0)) {
      TableReader g = top.Sub("game");
      g.FailAt("c", "K = 1 - N C D must be positive on every axis (policy (29)); with N = " + std::to_string(followers) +
                        " followers it is " + Describe(k.minCoeff()) + ": lower c or d");
    }
  }

  {
    TableReader t = top.Sub("assignment");
    const std::string solver = t.String("solver", "auto");
    if (solver == "auto") s.solver = AssignmentSolver::kAuto;
    else if (solver == "exhaustive") s.solver = AssignmentSolver::kExhaustive;
    else if (solver == "polynomial") s.solver = AssignmentSolver::kPolynomial;
    else t.FailAt("solver", "must be \"auto\", \"exhaustive\" or \"polynomial\", got \"" + solver + "\"");
    const double cases = ExhaustiveAssignmentCases(static_cast<int>(s.uavs.size()), static_cast<int>(s.slots_m.size()));
    if (s.solver == AssignmentSolver::kExhaustive && cases > kExhaustiveMaxCases) {
      char count[32];
      std::snprintf(count, sizeof count, cases < 1e15 ? "%.0f" : "%.3g", cases);
      t.FailAt("solver", std::string("the exhaustive search would enumerate ") + count + " leader and mapping choices (" +
                             std::to_string(s.uavs.size()) + " UAVs, " + std::to_string(s.slots_m.size()) +
                             " slots: N M!/(M-N+1)!), above its limit of 3628800: use \"polynomial\" (exact, O(N^3 M))");
    }
    auto has_uav = [&](const std::string& id) {
      for (const auto& u : s.uavs) if (u.id == id) return true;
      return false;
    };
    if (t.Node("leader")) {
      s.pinned_leader = t.String("leader", "");
      if (!has_uav(*s.pinned_leader)) t.FailAt("leader", "no UAV has id \"" + *s.pinned_leader + "\"");
    }
    TableReader slots = t.Sub("slots");
    if (slots.table()) {
      if (!s.pinned_leader) t.FailAt("slots", "pinning slots requires assignment.leader");
      std::map<int, std::string> taken;
      for (auto&& [k, node] : *slots.table()) {
        const std::string id(k.str());
        if (!has_uav(id)) slots.Fail(id, LineOf(node), "no UAV has this id");
        if (id == *s.pinned_leader) slots.Fail(id, LineOf(node), "the leader holds slot 0 and cannot be pinned to a slot");
        const int slot = slots.Integer(id, 0);
        if (slot < 1 || slot > static_cast<int>(s.slots_m.size())) {
          slots.Fail(id, LineOf(node), "slot must be in 1.." + std::to_string(s.slots_m.size()) + ", got " + std::to_string(slot));
        }
        if (taken.count(slot)) slots.Fail(id, LineOf(node), "slot " + std::to_string(slot) + " is already given to " + taken[slot]);
        taken[slot] = id;
        s.pinned_slots[id] = slot - 1;
      }
      for (const auto& u : s.uavs) {
        if (u.id != *s.pinned_leader && !s.pinned_slots.count(u.id)) {
          t.FailAt("slots", "follower \"" + u.id + "\" has no slot; pin every follower or none");
        }
      }
      slots.Finish();
    }
    t.Finish();
  }
  top.Finish();
  return s;
}

}  // namespace

SceneError::SceneError(std::string file, int line, std::string key, const std::string& reason)
    : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                         (key.empty() ? std::string() : key + ": ") + reason),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)) {}

Scenario ParseScene(std::string_view toml_text, const std::string& source_name) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    throw SceneError(source_name, static_cast<int>(e.source().begin.line), "",
                     "TOML syntax error: " + std::string(e.description()));
  }
  const std::string stem = std::filesystem::path(source_name).stem().string();
  Scenario s = ReadScene(root, source_name, stem.empty() ? "scene" : stem);
  s.source = source_name;
  return s;
}

Scenario LoadSceneFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw SceneError(path.string(), 0, "", std::string("cannot read scene file: ") + std::strerror(errno));
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw SceneError(path.string(), 0, "", "cannot read scene file: it is a directory");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneError(path.string(), 0, "", "cannot read scene file: read error");
  return ParseScene(text.str(), path.string());
}

}  // namespace uavform
