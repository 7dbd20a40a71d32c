#include "sim/scene_file.hpp"
#include "io/bad_input.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "io/read_file.hpp"
#include "run/schema.hpp"
#include "sim/assignment.hpp"
#include "sim/atmosphere.hpp"
#include "sim/toml_node.hpp"
#include "sim/units.hpp"

namespace uavform {
namespace {

// ---------------------------------------------------------------------------
// The range of every number a scene can hold (docs/scene-format.md lists them
// beside the keys). They are what a fixed-wing point-mass model can mean:
// small UAVs to airliners, subsonic (the model is incompressible), formations
// within 1000 km of the origin, and run lengths whose output fits on a disk.

// A closed range [lo, hi], or (lo, hi] with lo_open.
struct Range {
  double lo, hi;
  bool lo_open = false;
};

constexpr Range kTEnd_s{1e-3, 1e5};
constexpr Range kRate_hz{0.1, 1e4};
constexpr Range kRtol{1e-12, 1e-2};
constexpr Range kVMin_mps{0.0, 300.0};
constexpr Range kGammaMax_deg{1.0, 89.0};
constexpr Range kMass_kg{1e-3, 1e6};
constexpr Range kWingArea_m2{1e-4, 1e4};
constexpr Range kLength_m{0.01, 100.0};
constexpr Range kCgFraction{0.0, 1.0};
constexpr Range kCl0{-1.0, 2.0};
constexpr Range kClAlpha_per_rad{0.1, 10.0};
constexpr Range kCd0{0.0, 1.0};
constexpr Range kInduced{0.0, 1.0};
constexpr Range kCruiseSpeed_mps{1.0, 300.0};
constexpr Range kAltitude_m{-500.0, 1e4};
constexpr Range kGravity_mps2{0.1, 30.0};
constexpr Range kPosition_m{-1e6, 1e6};  // positions, slot offsets, the relative frame's origin
constexpr Range kWeight{1e-6, 1e6};      // q, r, weight_scale
constexpr Range kCoupling{0.0, 10.0};    // c, d
constexpr Range kChi0Magnitude{1e-6, 1e6};
constexpr Range kTolerance{1e-12, 1e3};
constexpr long kMaxIterationsMax = 1000000;
constexpr Range kConvergedW_m2{1e-12, 1e12};
constexpr Range kDvMax_mps{1e-3, 300.0};
constexpr Range kGain{0.0, 1e6};
constexpr Range kTau_s{1e-3, 10.0};
constexpr Range kThrust_N{0.0, 1e7};
constexpr Range kAlphaLimit_deg{-30.0, 30.0};  // the linear lift model's range (airframe.hpp)
constexpr Range kBankMax_deg{0.1, 89.0};
constexpr Range kSpeed_mps{0.0, 300.0, true};
constexpr Range kGamma_deg{-80.0, 80.0};
constexpr Range kHeading_deg{-360.0, 360.0};
constexpr Range kWind_mps{-50.0, 50.0};      // steady wind and gust amplitudes, per component
constexpr Range kRoughness_m{1e-3, 5.0};     // z0 of the log shear
constexpr Range kW20_mps{0.0, 50.0};         // the turbulence's wind at 20 ft
constexpr Range kGustStart_s{0.0, 1e5};
constexpr Range kGustLength_m{1.0, 1e4};
constexpr int kMaxGusts = 100;
constexpr Range kMinDistance_m{0.1, 1e4};
constexpr Range kSensing_m{0.1, 1e5};
constexpr Range kBarrierRate_per_s{1e-3, 100.0};
constexpr Range kTauV_s{1e-3, 100.0};
constexpr Range kLeaderShare{0.0, 1.0};
constexpr Range kStallMargin_mps{0.0, 100.0};
constexpr Range kBaselineGain_per_s{1e-4, 100.0};
constexpr int kMaxUavs = 500;  // the polynomial assignment of 500 UAVs to 499 slots took 5.0 s (1000: 82 s)
constexpr int kMaxSlots = 1000;
// t_end_s * control_rate_hz: Algorithm 1 calls, each restarting CVODE.
constexpr double kMaxControlSamples = 1e7;
// t_end_s * output_rate_hz * UAVs: trajectory.csv rows, about 324 bytes each
// for the paper's scenario, so 2e7 rows are about 6.5 GB on disk.
constexpr double kMaxTrajectoryRows = 2e7;

// A derived value (not one the user wrote), to `digits` significant digits.
std::string Derived(double v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return FormatNumber(std::strtod(buf, nullptr));
}

std::string Vec(const Eigen::Vector3d& v) { return "[" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " + FormatNumber(v.z()) + "]"; }

std::string Text(const Range& r) { return std::string(r.lo_open ? "(" : "[") + FormatNumber(r.lo) + ", " + FormatNumber(r.hi) + "]"; }
bool Contains(const Range& r, double v) { return (r.lo_open ? v > r.lo : v >= r.lo) && v <= r.hi; }

// A count of leader/mapping choices: exact below 1e15, else three digits.
std::string Count(double n) {
  if (n < 1e15) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", n);
    return buf;
  }
  return Derived(n, 3);
}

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
  // At the key's own line, or the table's when the key is not written.
  [[noreturn]] void FailAt(const std::string& key, const std::string& reason) const { Fail(key, LineAt(key), reason); }

  std::string Qualified(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  int line() const { return line_; }
  int LineAt(const std::string& key) const {
    const toml::node* n = Node(key);
    return n ? LineOf(*n) : line_;
  }

  const toml::node* Node(const std::string& key) const { return table_ ? table_->get(key) : nullptr; }
  bool Has(const std::string& key) const { return Node(key) != nullptr; }

  const toml::node* Use(const std::string& key) {
    used_.insert(key);
    return Node(key);
  }

  // A number in range r; the default when the key is not written.
  double Number(const std::string& key, double fallback, const Range& r) {
    const toml::node* n = Use(key);
    if (!n) return fallback;
    return AsNumber(*n, key, &r);
  }

  double AsNumber(const toml::node& n, const std::string& key, const Range* r = nullptr) const {
    if (!n.is_number()) Fail(key, LineOf(n), std::string("expected a number, got ") + TypeName(n));
    const double v = *n.value<double>();
    if (!std::isfinite(v)) Fail(key, LineOf(n), "must be finite, got " + FormatNumber(v));
    if (r && !Contains(*r, v)) Fail(key, LineOf(n), "must be in " + Text(*r) + ", got " + FormatNumber(v));
    return v;
  }

  // Integers are read as 64 bits and range-checked before they are narrowed.
  int Integer(const std::string& key, int fallback, long lo, long hi) {
    const toml::node* n = Use(key);
    if (!n) return fallback;
    const int64_t v = AsInteger(*n, key);
    if (v < lo || v > hi) {
      Fail(key, LineOf(*n), "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
    }
    return static_cast<int>(v);
  }
  int64_t AsInteger(const toml::node& n, const std::string& key) const {
    if (!n.is_integer()) Fail(key, LineOf(n), std::string("expected an integer, got ") + TypeName(n));
    return *n.value<int64_t>();
  }

  std::string String(const std::string& key, const std::string& fallback) {
    const toml::node* n = Use(key);
    if (!n) return fallback;
    if (!n->is_string()) Fail(key, LineOf(*n), std::string("expected a string, got ") + TypeName(*n));
    return *n->value<std::string>();
  }

  // Three numbers, each in range r (when given); errors name the component.
  Eigen::Vector3d Vec3(const std::string& key, const Eigen::Vector3d& fallback, const Range* r = nullptr) {
    const toml::node* n = Use(key);
    if (!n) return fallback;
    return AsVec3(*n, key, r);
  }

  Eigen::Vector3d AsVec3(const toml::node& n, const std::string& key, const Range* r = nullptr) const {
    const toml::array* a = n.as_array();
    if (!a || a->size() != 3) {
      Fail(key, LineOf(n), std::string("expected an array of 3 numbers, got ") +
                               (a ? "an array of " + std::to_string(a->size()) : std::string(TypeName(n))));
    }
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = AsNumber(*a->get(i), key + "[" + std::to_string(i) + "]", r);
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

// Several keys share the blame for a derived quantity: the error is reported
// at the first of them that the file writes (or at the first key, at its
// table's line, if the file writes none of them).
struct Suspect {
  const TableReader* table;
  const char* key;
};
[[noreturn]] void FailAtFirstWritten(std::initializer_list<Suspect> suspects, const std::string& reason) {
  for (const Suspect& s : suspects) {
    if (s.table->Has(s.key)) s.table->FailAt(s.key, reason);
  }
  suspects.begin()->table->FailAt(suspects.begin()->key, reason);
}

// A name is one plain path component: it names the output folder out/<name>/.
bool IsPlainName(const std::string& name) {
  if (name.empty() || name == "." || name == ".." || name.size() > 255 || name[0] == '-') return false;
  for (unsigned char c : name) {
    if (c == '/' || c == '\\' || c < 0x20 || c == 0x7f) return false;
  }
  return true;
}

std::string Quoted(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

constexpr const char* kNameRule =
    "must be a plain folder name for out/<name>/ (not \".\" or \"..\", no \"/\" or \"\\\", no control characters, no "
    "leading \"-\", at most 255 bytes), got ";

// Reads a scene, one table at a time, in the order the checks that span
// tables need: each reader below reads one table, and CheckFlyable and
// CheckFormation hold the checks that need several. The tables' readers
// stay, so that a check can blame the first key the file writes.
class SceneReader {
 public:
  SceneReader(const toml::table& root, const std::string& file) : file_(file), top_(file, &root, "", 1) {}

  Scenario Read(const std::string& default_name) {
    ReadName(default_name);
    ReadSimulation();
    ReadAirframe();
    ReadFlight();
    ReadGame();
    ReadLimiter();
    ReadAutopilot();
    ReadWind();
    ReadTurbulence();
    ReadGusts();
    CheckFlyable();
    ReadFormation();  // before [assignment], which refers to slot numbers
    ReadUavs();
    CheckFormation();
    ReadAssignment();
    ReadSafety();
    ReadController();
    top_.Finish();
    return s_;
  }

 private:
  void ReadName(const std::string& default_name);
  void ReadSimulation();
  void ReadAirframe();
  void ReadFlight();
  void ReadGame();
  void ReadChi0();
  void ReadLimiter();
  void ReadAutopilot();
  void ReadWind();
  void ReadTurbulence();
  void ReadGusts();
  void CheckFlyable();
  void ReadFormation();
  void ReadUavs();
  UavSpec ReadUav(TableReader& t, std::map<std::string, int>& first_line) const;
  void CheckFormation();
  void ReadAssignment();
  void ReadSafety();
  void ReadController();
  void ReadPinnedSlots(TableReader& t);
  bool HasUav(const std::string& id) const {
    for (const auto& u : s_.uavs) if (u.id == id) return true;
    return false;
  }

  std::string file_;
  Scenario s_;
  TableReader top_;
  TableReader sim_{file_, nullptr, "simulation", 1}, air_{file_, nullptr, "airframe", 1}, flight_{file_, nullptr, "flight", 1};
  TableReader game_{file_, nullptr, "game", 1}, ap_{file_, nullptr, "autopilot", 1}, formation_{file_, nullptr, "formation", 1};
  TableReader wind_{file_, nullptr, "wind", 1};
  const toml::node* uav_node_ = nullptr;  // [[uav]]
};

void SceneReader::ReadName(const std::string& default_name) {
  s_.name = top_.String("name", default_name);
  if (!IsPlainName(s_.name)) {
    top_.FailAt("name", kNameRule + Quoted(s_.name) + (top_.Has("name") ? "" : " (taken from the file name: set name)"));
  }
  s_.description = top_.String("description", "");
}

void SceneReader::ReadSimulation() {
  Scenario& s = s_;
  TableReader& sim = sim_ = top_.Sub("simulation");
  s.t_end_s = sim.Number("t_end_s", s.t_end_s, kTEnd_s);
  s.control_rate_hz = sim.Number("control_rate_hz", s.control_rate_hz, kRate_hz);
  s.output_rate_hz = sim.Number("output_rate_hz", s.output_rate_hz, kRate_hz);
  s.rtol = sim.Number("rtol", s.rtol, kRtol);
  const std::string integrator = sim.String("integrator", ToString(s.integrator));
  if (integrator == "cvode") s.integrator = IntegratorKind::kCvode;
  else if (integrator == "arkode") s.integrator = IntegratorKind::kArkode;
  else sim.FailAt("integrator", "must be \"cvode\" or \"arkode\", got " + Quoted(integrator));
  s.v_min_mps = sim.Number("v_min_mps", s.v_min_mps, kVMin_mps);
  s.gamma_max_rad = DegToRad(sim.Number("gamma_max_deg", RadToDeg(s.gamma_max_rad), kGammaMax_deg));
  sim.Finish();
  const double control_samples = s.t_end_s * s.control_rate_hz;
  if (control_samples > kMaxControlSamples) {
    FailAtFirstWritten({{&sim, "control_rate_hz"}, {&sim, "t_end_s"}},
                       "t_end_s * control_rate_hz = " + FormatNumber(s.t_end_s) + " * " + FormatNumber(s.control_rate_hz) + " = " +
                           Derived(control_samples, 3) + " control samples, above the limit of " + FormatNumber(kMaxControlSamples) +
                           ": lower t_end_s or control_rate_hz");
  }
}

void SceneReader::ReadAirframe() {
  TableReader& air = air_ = top_.Sub("airframe");
  Airframe& a = s_.airframe;
  a.mass_kg = air.Number("mass_kg", a.mass_kg, kMass_kg);
  a.wing_area_m2 = air.Number("wing_area_m2", a.wing_area_m2, kWingArea_m2);
  a.length_m = air.Number("length_m", a.length_m, kLength_m);
  a.semi_span_m = air.Number("semi_span_m", a.semi_span_m, kLength_m);
  a.cg_fraction = air.Number("cg_fraction", a.cg_fraction, kCgFraction);
  a.cl0 = air.Number("cl0", a.cl0, kCl0);
  a.cl_alpha_per_rad = air.Number("cl_alpha_per_rad", a.cl_alpha_per_rad, kClAlpha_per_rad);
  a.cd0 = air.Number("cd0", a.cd0, kCd0);
  a.k_induced = air.Number("k_induced", a.k_induced, kInduced);
  air.Finish();
}

void SceneReader::ReadFlight() {
  Scenario& s = s_;
  TableReader& flight = flight_ = top_.Sub("flight");
  TableReader& sim = sim_;
  s.cruise_velocity_mps = flight.Vec3("cruise_velocity_mps", s.cruise_velocity_mps);
  if (s.cruise_velocity_mps.z() != 0.0) {
    flight.FailAt("cruise_velocity_mps", "the baseline motion must be level (z = 0), got " + Vec(s.cruise_velocity_mps));
  }
  const double cruise_speed = s.cruise_velocity_mps.norm();
  if (!Contains(kCruiseSpeed_mps, cruise_speed)) {
    flight.FailAt("cruise_velocity_mps", "the cruise speed must be in " + Text(kCruiseSpeed_mps) + " m/s, got " +
                                             Derived(cruise_speed, 6) + " from " + Vec(s.cruise_velocity_mps));
  }
  s.altitude_m = flight.Number("altitude_m", s.altitude_m, kAltitude_m);
  s.gravity_mps2 = flight.Number("gravity_mps2", s.gravity_mps2, kGravity_mps2);
  s.relative_origin_m = flight.Vec3("relative_origin_m", s.relative_origin_m, &kPosition_m);
  flight.Finish();
  if (!(s.v_min_mps < cruise_speed)) {
    sim.FailAt("v_min_mps", "must be below the cruise speed |flight.cruise_velocity_mps| = " + Derived(cruise_speed, 6) +
                                " m/s (the run would stop at t = 0), got " + FormatNumber(s.v_min_mps));
  }
}

void SceneReader::ReadGame() {
  Scenario& s = s_;
  TableReader& game = game_ = top_.Sub("game");
  GameWeights& g = s.weights;
  g.q_leader = game.Vec3("q_leader", g.q_leader, &kWeight);
  g.r_leader = game.Vec3("r_leader", g.r_leader, &kWeight);
  g.q_follower = game.Vec3("q_follower", g.q_follower, &kWeight);
  g.r_follower = game.Vec3("r_follower", g.r_follower, &kWeight);
  g.c = game.Vec3("c", g.c, &kCoupling);
  g.d = game.Vec3("d", g.d, &kCoupling);
  s.weight_scale = game.Number("weight_scale", s.weight_scale, kWeight);
  ReadChi0();
  s.sng.tolerance = game.Number("tolerance", s.sng.tolerance, kTolerance);
  s.sng.max_iterations = game.Integer("max_iterations", s.sng.max_iterations, 1, kMaxIterationsMax);
  s.converged_w_m2 = game.Number("converged_w_m2", s.converged_w_m2, kConvergedW_m2);
  game.Finish();
}

// chi0 is either the start of every Algorithm 1 call (three numbers) or
// "previous": the last sample's converged costates, the first call from
// the default (1, 1, 1).
void SceneReader::ReadChi0() {
  Scenario& s = s_;
  TableReader& game = game_;
  const toml::node* chi0_node = game.Node("chi0");
  if (chi0_node && chi0_node->is_string()) {
    const std::string v = game.String("chi0", "");
    if (v != "previous") game.FailAt("chi0", "expected an array of 3 numbers or \"previous\", got " + Quoted(v));
    s.chi0_start = Chi0Start::kPrevious;
  } else {
    s.sng.chi0 = game.Vec3("chi0", s.sng.chi0);
  }
  for (int i = 0; i < 3; ++i) {
    if (!Contains(kChi0Magnitude, std::abs(s.sng.chi0[i]))) {
      game.Fail("chi0[" + std::to_string(i) + "]", game.LineAt("chi0"),
                "must be in [" + FormatNumber(-kChi0Magnitude.hi) + ", " + FormatNumber(-kChi0Magnitude.lo) + "] or " +
                    Text(kChi0Magnitude) + " (no zero: its sign selects the stabilising root), got " + FormatNumber(s.sng.chi0[i]));
    }
  }
}

void SceneReader::ReadLimiter() {
  Scenario& s = s_;
  TableReader t = top_.Sub("limiter");
  const std::string kind = t.String("kind", ToString(s.limiter.kind));
  if (kind == "none") s.limiter.kind = LimiterKind::kNone;
  else if (kind == "clamp") s.limiter.kind = LimiterKind::kClamp;
  else if (kind == "tanh") s.limiter.kind = LimiterKind::kTanh;
  else t.FailAt("kind", "must be \"none\", \"clamp\" or \"tanh\", got \"" + kind + "\"");
  s.limiter.dv_max_mps = t.Number("dv_max_mps", s.limiter.dv_max_mps, kDvMax_mps);
  t.Finish();
}

void SceneReader::ReadAutopilot() {
  Scenario& s = s_;
  TableReader& ap = ap_ = top_.Sub("autopilot");
  s.gains.kp = ap.Vec3("kp", s.gains.kp, &kGain);
  s.gains.kd = ap.Vec3("kd", s.gains.kd, &kGain);
  const Eigen::Vector3d tau =
      ap.Vec3("actuator_tau_s", Eigen::Vector3d(s.lag.thrust_s, s.lag.alpha_s, s.lag.sigma_s), &kTau_s);
  s.lag = {tau[0], tau[1], tau[2]};
  InputLimits& l = s.limits;
  l.thrust_min_N = ap.Number("thrust_min_N", l.thrust_min_N, kThrust_N);
  l.thrust_max_N = ap.Number("thrust_max_N", l.thrust_max_N, kThrust_N);
  if (!(l.thrust_max_N > l.thrust_min_N)) {
    ap.FailAt("thrust_max_N", "must exceed thrust_min_N = " + FormatNumber(l.thrust_min_N) + ", got " + FormatNumber(l.thrust_max_N));
  }
  const double alpha_min_deg = ap.Number("alpha_min_deg", RadToDeg(l.alpha_min_rad), kAlphaLimit_deg);
  const double alpha_max_deg = ap.Number("alpha_max_deg", RadToDeg(l.alpha_max_rad), kAlphaLimit_deg);
  if (!(alpha_max_deg > alpha_min_deg)) {
    ap.FailAt("alpha_max_deg", "must exceed alpha_min_deg = " + FormatNumber(alpha_min_deg) + ", got " + FormatNumber(alpha_max_deg));
  }
  l.alpha_min_rad = DegToRad(alpha_min_deg);
  l.alpha_max_rad = DegToRad(alpha_max_deg);
  l.sigma_max_rad = DegToRad(ap.Number("bank_max_deg", RadToDeg(l.sigma_max_rad), kBankMax_deg));
  ap.Finish();
}

// [wind]: the steady wind and its shear with height.
void SceneReader::ReadWind() {
  WindSpec& w = s_.atmosphere.wind;
  TableReader& t = wind_ = top_.Sub("wind");
  w.steady_mps = t.Vec3("steady_mps", w.steady_mps, &kWind_mps);
  const std::string shear = t.String("shear", ToString(w.shear));
  if (shear == "none") w.shear = ShearModel::kNone;
  else if (shear == "log") w.shear = ShearModel::kLog;
  else t.FailAt("shear", "must be \"none\" or \"log\", got " + Quoted(shear));
  w.z0_m = t.Number("z0_m", w.z0_m, kRoughness_m);
  w.ground_altitude_m = t.Number("ground_altitude_m", w.ground_altitude_m, kAltitude_m);
  if (!(w.ground_altitude_m < s_.altitude_m)) {
    t.FailAt("ground_altitude_m", "must be below flight.altitude_m = " + FormatNumber(s_.altitude_m) + ", got " +
                                      FormatNumber(w.ground_altitude_m));
  }
  t.Finish();
}

// [turbulence]: Dryden, by a named intensity or W20.
void SceneReader::ReadTurbulence() {
  TurbulenceSpec& tu = s_.atmosphere.turbulence;
  TableReader t = top_.Sub("turbulence");
  const std::string model = t.String("model", t.table() ? "dryden" : ToString(tu.model));
  if (model == "none") tu.model = TurbulenceModel::kNone;
  else if (model == "dryden") tu.model = TurbulenceModel::kDryden;
  else t.FailAt("model", "must be \"none\" or \"dryden\", got " + Quoted(model));
  if (t.Has("intensity") && t.Has("w20_mps")) t.FailAt("w20_mps", "give intensity or w20_mps, not both");
  if (t.Has("w20_mps")) {
    tu.w20_mps = t.Number("w20_mps", tu.w20_mps, kW20_mps);
  } else {
    const std::string intensity = t.String("intensity", "moderate");
    if (intensity == "light") tu.w20_mps = kW20Light_mps;
    else if (intensity == "moderate") tu.w20_mps = kW20Moderate_mps;
    else if (intensity == "severe") tu.w20_mps = kW20Severe_mps;
    else t.FailAt("intensity", "must be \"light\", \"moderate\" or \"severe\" (W20 = 15, 30, 45 kt), got " + Quoted(intensity));
  }
  const std::string field = t.String("field", ToString(tu.field));
  if (field == "frozen") tu.field = TurbulenceField::kFrozen;
  else if (field == "per_uav") tu.field = TurbulenceField::kPerUav;
  else t.FailAt("field", "must be \"frozen\" or \"per_uav\", got " + Quoted(field));
  if (const toml::node* n = t.Use("seed")) {
    const int64_t seed = t.AsInteger(*n, "seed");
    if (seed < 0) t.Fail("seed", LineOf(*n), "must be an integer >= 0, got " + std::to_string(seed));
    tu.seed = static_cast<std::uint64_t>(seed);
  }
  t.Finish();
}

// [[gust]]: any number of 1 - cos discrete gusts.
void SceneReader::ReadGusts() {
  const toml::node* n = top_.Use("gust");
  if (!n) return;
  const toml::array* a = n->as_array();
  if (a && a->empty()) return;  // gust = []: none
  if (!a || !a->is_array_of_tables()) top_.Fail("gust", LineOf(*n), "expected an array of tables [[gust]]");
  if (static_cast<int>(a->size()) > kMaxGusts) {
    top_.Fail("gust", LineOf(*n), "at most " + std::to_string(kMaxGusts) + " gusts, got " + std::to_string(a->size()));
  }
  for (size_t i = 0; i < a->size(); ++i) {
    TableReader t(file_, a->get(i)->as_table(), "gust[" + std::to_string(i) + "]", LineOf(*a->get(i)));
    GustSpec g;
    for (const char* key : {"start_s", "length_m", "amplitude_mps"}) {
      if (!t.Has(key)) t.Fail(key, t.line(), "missing required key");
    }
    g.start_s = t.Number("start_s", 0, kGustStart_s);
    g.length_m = t.Number("length_m", 0, kGustLength_m);
    g.amplitude_mps = t.Vec3("amplitude_mps", Eigen::Vector3d::Zero(), &kWind_mps);
    t.Finish();
    s_.atmosphere.gusts.push_back(g);
  }
}

// The trim: a scene that cannot fly its cruise ground velocity in the mean
// wind at its altitude (airspeed |V - W|, inclined to the air by
// gamma = asin(-W_z / |V - W|)), or only outside its input limits, cannot
// start. In a wind the wind is named first: it is what moved the trim.
void SceneReader::CheckFlyable() {
  const Scenario& s = s_;
  const TableReader &air = air_, &flight = flight_, &ap = ap_, &sim = sim_, &wind = wind_;
  const Eigen::Vector3d air_velocity = s.cruise_velocity_mps - MeanWind(s.atmosphere.wind, s.altitude_m);
  const double cruise_speed = air_velocity.norm();
  if (!s.atmosphere.wind.steady_mps.isZero(0.0)) {
    if (!Contains(kCruiseSpeed_mps, cruise_speed)) {
      FailAtFirstWritten({{&wind, "steady_mps"}, {&flight, "cruise_velocity_mps"}},
                         "the cruise airspeed |flight.cruise_velocity_mps - wind at flight.altitude_m| must be in " +
                             Text(kCruiseSpeed_mps) + " m/s, got " + Derived(cruise_speed, 6) + " from " + Vec(air_velocity));
    }
    if (!(s.v_min_mps < cruise_speed)) {
      FailAtFirstWritten({{&sim, "v_min_mps"}, {&wind, "steady_mps"}},
                         "simulation.v_min_mps = " + FormatNumber(s.v_min_mps) + " must be below the cruise airspeed " +
                             Derived(cruise_speed, 6) + " m/s in this wind (the run would stop at t = 0)");
    }
  }
  const Airframe& a = s.airframe;
  const double rho = IsaDensity_kgpm3(s.altitude_m);
  const bool windy = !s.atmosphere.wind.steady_mps.isZero(0.0);
  const double gamma_air = std::asin(std::clamp(air_velocity.z() / cruise_speed, -1.0, 1.0));
  const std::string in_wind = !windy ? std::string()
                                     : " (wind.steady_mps = " + Vec(s.atmosphere.wind.steady_mps) +
                                           " m/s makes the air velocity " + Vec(air_velocity) + " m/s)";
  Trim trim;
  try {
    trim = SolveTrim(cruise_speed, a, {rho, s.gravity_mps2}, gamma_air);
  } catch (const TrimError& e) {
    if (windy) {
      wind.FailAt("steady_mps", e.reason() + in_wind + "; a weaker wind or another cruise velocity may trim");
    }
    FailAtFirstWritten(
        {{&air, "mass_kg"}, {&air, "wing_area_m2"}, {&flight, "cruise_velocity_mps"}, {&flight, "altitude_m"},
         {&flight, "gravity_mps2"}, {&air, "cl0"}, {&air, "cl_alpha_per_rad"}, {&air, "cd0"}, {&air, "k_induced"}},
        e.reason() + " (airframe.mass_kg = " + FormatNumber(a.mass_kg) + ", airframe.wing_area_m2 = " + FormatNumber(a.wing_area_m2) +
            ", airframe.cl0 = " + FormatNumber(a.cl0) + ", airframe.cl_alpha_per_rad = " + FormatNumber(a.cl_alpha_per_rad) +
            ", airframe.cd0 = " + FormatNumber(a.cd0) + ", airframe.k_induced = " + FormatNumber(a.k_induced) +
            ", flight.cruise_velocity_mps = " + Vec(s.cruise_velocity_mps) + ", flight.altitude_m = " + FormatNumber(s.altitude_m) +
            " (" + Derived(rho, 5) + " kg/m^3), flight.gravity_mps2 = " + FormatNumber(s.gravity_mps2) + ")");
  }
  const InputLimits& l = s.limits;
  const std::string needs = "the trim at V = " + Derived(cruise_speed, 6) + " m/s" + in_wind + " needs ";
  const std::string fix = windy ? "; widen the limit, or change the wind, the airframe or the cruise velocity"
                                : "; widen the limit, or change the airframe or the cruise speed";
  const std::string alpha = needs + "alpha = " + Derived(RadToDeg(trim.alpha_rad)) + " deg, ";
  const std::string thrust = needs + "a thrust of " + Derived(trim.thrust_N) + " N, ";
  if (trim.alpha_rad > l.alpha_max_rad) ap.FailAt("alpha_max_deg", alpha + "above alpha_max_deg = " + Derived(RadToDeg(l.alpha_max_rad), 6) + fix);
  if (trim.alpha_rad < l.alpha_min_rad) ap.FailAt("alpha_min_deg", alpha + "below alpha_min_deg = " + Derived(RadToDeg(l.alpha_min_rad), 6) + fix);
  if (trim.thrust_N > l.thrust_max_N) ap.FailAt("thrust_max_N", thrust + "above thrust_max_N = " + FormatNumber(l.thrust_max_N) + fix);
  if (trim.thrust_N < l.thrust_min_N) ap.FailAt("thrust_min_N", thrust + "below thrust_min_N = " + FormatNumber(l.thrust_min_N) + fix);
}

void SceneReader::ReadFormation() {
  Scenario& s = s_;
  TableReader& formation = formation_ = top_.Sub("formation");
  const toml::node* n = formation.Use("slots_m");
  if (!n) formation.Fail("slots_m", formation.line(), "missing required key");
  const toml::array* a = n->as_array();
  if (!a) formation.Fail("slots_m", LineOf(*n), std::string("expected an array of [x, y, z] offsets, got ") + TypeName(*n));
  if (static_cast<int>(a->size()) > kMaxSlots) {
    formation.Fail("slots_m", LineOf(*n), "at most " + std::to_string(kMaxSlots) + " slots, got " + std::to_string(a->size()));
  }
  for (size_t i = 0; i < a->size(); ++i) {
    s.slots_m.push_back(formation.AsVec3(*a->get(i), "slots_m[" + std::to_string(i) + "]", &kPosition_m));
  }
  formation.Finish();
}

void SceneReader::ReadUavs() {
  TableReader& top = top_;
  const toml::node* n = uav_node_ = top.Use("uav");
  if (!n) top.Fail("uav", 1, "missing required array of tables [[uav]]");
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables()) top.Fail("uav", LineOf(*n), "expected an array of tables [[uav]]");
  if (static_cast<int>(a->size()) > kMaxUavs) {
    top.Fail("uav", LineOf(*n), "at most " + std::to_string(kMaxUavs) + " UAVs, got " + std::to_string(a->size()));
  }
  std::map<std::string, int> first_line;
  for (size_t i = 0; i < a->size(); ++i) {
    TableReader t(file_, a->get(i)->as_table(), "uav[" + std::to_string(i) + "]", LineOf(*a->get(i)));
    s_.uavs.push_back(ReadUav(t, first_line));
  }
}

// One [[uav]] table; first_line holds the ids so far, with their lines.
UavSpec SceneReader::ReadUav(TableReader& t, std::map<std::string, int>& first_line) const {
  const Scenario& s = s_;
  UavSpec u;
  const toml::node* idn = t.Use("id");
  if (!idn) t.Fail("id", t.line(), "missing required key");
  if (!idn->is_string() || idn->value<std::string>()->empty()) {
    t.Fail("id", LineOf(*idn), std::string("expected a non-empty string, got ") + TypeName(*idn));
  }
  u.id = *idn->value<std::string>();
  if (!run::IsUavId(u.id)) t.Fail("id", LineOf(*idn), std::string("must be ") + run::kUavIdRule);
  if (auto it = first_line.find(u.id); it != first_line.end()) {
    t.Fail("id", LineOf(*idn), "duplicate id \"" + u.id + "\" (first used on line " + std::to_string(it->second) + ")");
  }
  first_line[u.id] = LineOf(*idn);
  const toml::node* pn = t.Use("position_m");
  if (!pn) t.Fail("position_m", t.line(), "missing required key");
  u.position_m = t.AsVec3(*pn, "position_m", &kPosition_m);
  if (t.Has("speed_mps")) {
    u.speed_mps = t.Number("speed_mps", 0, kSpeed_mps);
    if (*u.speed_mps < s.v_min_mps) {
      t.FailAt("speed_mps", "must be at least simulation.v_min_mps = " + FormatNumber(s.v_min_mps) +
                                " (the run would stop at t = 0), got " + FormatNumber(*u.speed_mps));
    }
  }
  if (t.Has("gamma_deg")) {
    const double gamma_deg = t.Number("gamma_deg", 0, kGamma_deg);
    if (std::abs(DegToRad(gamma_deg)) > s.gamma_max_rad) {
      t.FailAt("gamma_deg", "must be within simulation.gamma_max_deg = " + Derived(RadToDeg(s.gamma_max_rad), 6) +
                                " (the run would stop at t = 0), got " + FormatNumber(gamma_deg));
    }
    u.gamma_rad = DegToRad(gamma_deg);
  }
  if (t.Has("heading_deg")) u.psi_rad = DegToRad(t.Number("heading_deg", 0, kHeading_deg));
  // Where the air has a ground (a [wind] table, or turbulence, which scales
  // with the height above it), a UAV starts above it and its roughness.
  const WindSpec& w = s.atmosphere.wind;
  const bool ground = wind_.table() || s.atmosphere.turbulence.model != TurbulenceModel::kNone;
  if (ground && !(u.position_m.z() > w.ground_altitude_m + w.z0_m)) {
    t.FailAt("position_m", "z must be above wind.ground_altitude_m + z0_m = " + FormatNumber(w.ground_altitude_m) + " + " +
                               FormatNumber(w.z0_m) + " m, got " + FormatNumber(u.position_m.z()));
  }
  t.Finish();
  return u;
}

// What the UAVs need of the formation, the game and the output.
void SceneReader::CheckFormation() {
  const Scenario& s = s_;
  const TableReader &top = top_, &formation = formation_, &game = game_, &sim = sim_;
  const toml::node* n = uav_node_;
  if (s.uavs.size() < 2) top.Fail("uav", LineOf(*n), "a formation needs at least two UAVs, got " + std::to_string(s.uavs.size()));
  const int followers = static_cast<int>(s.uavs.size()) - 1;
  if (static_cast<int>(s.slots_m.size()) < followers) {
    formation.FailAt("slots_m", "has " + std::to_string(s.slots_m.size()) + " slots for " + std::to_string(followers) +
                                    " followers; every follower needs a slot");
  }
  const Eigen::Vector3d k = LeaderGainK(s.weights, followers);
  for (int axis = 0; axis < 3; ++axis) {
    if (k[axis] > 0) continue;
    FailAtFirstWritten({{&game, "c"}, {&game, "d"}},
                       "K = 1 - N c d must be positive on every axis (policy (29)); on axis " +
                           std::string(1, "xyz"[axis]) + " N = " + std::to_string(followers) + " followers, c = " +
                           FormatNumber(s.weights.c[axis]) + " and d = " + FormatNumber(s.weights.d[axis]) + " give K = " +
                           Derived(k[axis]) + ": lower game.c or game.d, or fly fewer UAVs");
  }
  const double rows = s.t_end_s * s.output_rate_hz * static_cast<double>(s.uavs.size());
  if (rows > kMaxTrajectoryRows) {
    FailAtFirstWritten({{&sim, "output_rate_hz"}, {&sim, "t_end_s"}},
                       "t_end_s * output_rate_hz * UAVs = " + FormatNumber(s.t_end_s) + " * " + FormatNumber(s.output_rate_hz) + " * " +
                           std::to_string(s.uavs.size()) + " = " + Derived(rows, 3) +
                           " trajectory rows, above the limit of " + FormatNumber(kMaxTrajectoryRows) +
                           " (about 6.5 GB of trajectory.csv): lower t_end_s, output_rate_hz or the number of UAVs");
  }
}

void SceneReader::ReadAssignment() {
  Scenario& s = s_;
  TableReader t = top_.Sub("assignment");
  const std::string solver = t.String("solver", "auto");
  if (solver == "auto") s.solver = AssignmentSolver::kAuto;
  else if (solver == "exhaustive") s.solver = AssignmentSolver::kExhaustive;
  else if (solver == "polynomial") s.solver = AssignmentSolver::kPolynomial;
  else t.FailAt("solver", "must be \"auto\", \"exhaustive\" or \"polynomial\", got \"" + solver + "\"");
  const double cases = ExhaustiveAssignmentCases(static_cast<int>(s.uavs.size()), static_cast<int>(s.slots_m.size()));
  if (s.solver == AssignmentSolver::kExhaustive && cases > kExhaustiveMaxCases) {
    t.FailAt("solver", "the exhaustive search would enumerate " + Count(cases) + " leader and mapping choices (" +
                           std::to_string(s.uavs.size()) + " UAVs, " + std::to_string(s.slots_m.size()) +
                           " slots: N M!/(M-N+1)!), above its limit of " + Count(kExhaustiveMaxCases) +
                           ": use \"polynomial\" (exact, O(N^3 M))");
  }
  if (t.Node("leader")) {
    s.pinned_leader = t.String("leader", "");
    if (!HasUav(*s.pinned_leader)) t.FailAt("leader", "no UAV has id \"" + *s.pinned_leader + "\"");
  }
  ReadPinnedSlots(t);
  t.Finish();
}

// assignment.slots: every follower pinned to a slot of its own, or none.
void SceneReader::ReadPinnedSlots(TableReader& t) {
  Scenario& s = s_;
  TableReader slots = t.Sub("slots");
  if (!slots.table()) return;
  if (!s.pinned_leader) t.FailAt("slots", "pinning slots requires assignment.leader");
  std::map<int64_t, std::string> taken;
  for (auto&& [k, node] : *slots.table()) {
    const std::string id(k.str());
    if (!HasUav(id)) slots.Fail(id, LineOf(node), "no UAV has this id");
    if (id == *s.pinned_leader) slots.Fail(id, LineOf(node), "the leader holds slot 0 and cannot be pinned to a slot");
    slots.Use(id);
    const int64_t slot = slots.AsInteger(node, id);
    if (slot < 1 || slot > static_cast<int64_t>(s.slots_m.size())) {
      slots.Fail(id, LineOf(node), "slot must be in 1.." + std::to_string(s.slots_m.size()) + ", got " + std::to_string(slot));
    }
    if (taken.count(slot)) slots.Fail(id, LineOf(node), "slot " + std::to_string(slot) + " is already given to " + taken[slot]);
    taken[slot] = id;
    s.pinned_slots[id] = static_cast<int>(slot) - 1;
  }
  for (const auto& u : s.uavs) {
    if (u.id != *s.pinned_leader && !s.pinned_slots.count(u.id)) {
      t.FailAt("slots", "follower \"" + u.id + "\" has no slot; pin every follower or none");
    }
  }
  slots.Finish();
}

// [safety]: the collision-avoidance filter; its distance must fit between
// the formation's slots, or the filter would keep the UAVs from them.
void SceneReader::ReadSafety() {
  SafetySpec& f = s_.safety;
  TableReader t = top_.Sub("safety");
  if (const toml::node* n = t.Use("enabled")) {
    if (!n->is_boolean()) t.Fail("enabled", LineOf(*n), std::string("expected true or false, got ") + TypeName(*n));
    f.enabled = *n->value<bool>();
  } else {
    f.enabled = t.table() != nullptr;  // a [safety] table turns it on
  }
  const std::string method = t.String("method", "cbf");
  if (method != "cbf") t.FailAt("method", "must be \"cbf\" (the only filter), got " + Quoted(method));
  f.min_distance_m = t.Number("min_distance_m", f.min_distance_m, kMinDistance_m);
  f.sensing_radius_m = t.Number("sensing_radius_m", f.sensing_radius_m, kSensing_m);
  f.alpha1_per_s = t.Number("alpha1_per_s", f.alpha1_per_s, kBarrierRate_per_s);
  f.alpha2_per_s = t.Number("alpha2_per_s", f.alpha2_per_s, kBarrierRate_per_s);
  f.tau_v_s = t.Number("tau_v_s", f.tau_v_s, kTauV_s);
  f.leader_share = t.Number("leader_share", f.leader_share, kLeaderShare);
  f.stall_margin_mps = t.Number("stall_margin_mps", f.stall_margin_mps, kStallMargin_mps);
  if (f.enabled && !(f.sensing_radius_m > f.min_distance_m)) {
    t.FailAt("sensing_radius_m", "must exceed min_distance_m = " + FormatNumber(f.min_distance_m) + ", got " +
                                     FormatNumber(f.sensing_radius_m));
  }
  // The closest slots as written (a distance typed to the digits printed
  // here is that distance).
  const SlotSpacing closest = ClosestSlots(s_.slots_m);
  if (f.enabled && closest.b >= 0 && f.min_distance_m > closest.distance_m * (1 + 1e-12)) {
    auto name = [](int slot) { return slot < 0 ? std::string("the leader's place") : "slot " + std::to_string(slot + 1); };
    t.FailAt("min_distance_m", "must not exceed the closest pair of slots, " + name(closest.a) + " and " + name(closest.b) +
                                   " at " + Derived(closest.distance_m, 12) + " m, got " + FormatNumber(f.min_distance_m));
  }
  // The filter keeps the airspeed above v_min + the margin: at the cruise
  // airspeed that must hold, or every sample is infeasible.
  const double cruise_airspeed = (s_.cruise_velocity_mps - MeanWind(s_.atmosphere.wind, s_.altitude_m)).norm();
  if (f.enabled && !(s_.v_min_mps + f.stall_margin_mps < cruise_airspeed)) {
    t.FailAt("stall_margin_mps", "simulation.v_min_mps + stall_margin_mps = " + FormatNumber(s_.v_min_mps) + " + " +
                                     FormatNumber(f.stall_margin_mps) + " m/s must be below the cruise airspeed " +
                                     Derived(cruise_airspeed, 6) + " m/s (the filter's speed floor would rule out cruise)");
  }
  t.Finish();
}

// [controller]: the paper's game or a baseline.
void SceneReader::ReadController() {
  ControllerSpec& c = s_.controller;
  TableReader t = top_.Sub("controller");
  const std::string kind = t.String("kind", ToString(c.kind));
  if (kind == "sng") c.kind = ControllerKind::kSng;
  else if (kind == "pd_slot") c.kind = ControllerKind::kPdSlot;
  else if (kind == "consensus") c.kind = ControllerKind::kConsensus;
  else t.FailAt("kind", "must be \"sng\", \"pd_slot\" or \"consensus\", got " + Quoted(kind));
  c.gain_per_s = t.Number("gain_per_s", c.gain_per_s, kBaselineGain_per_s);
  t.Finish();
}

Scenario ReadScene(const toml::table& root, const std::string& file, const std::string& default_name) {
  return SceneReader(root, file).Read(default_name);
}

}  // namespace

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
  // A FIFO would block in open() and a device never end: ReadWholeFile
  // refuses them unread.
  return ParseScene(io::ReadWholeFile(path, "scene file"), path.string());
}

}  // namespace uavform
