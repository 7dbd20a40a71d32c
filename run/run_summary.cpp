#include "run/run_summary.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include "io/bad_input.hpp"
#include "run/run_error.hpp"
#include "run/run_writer.hpp"

namespace uavform::run {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr double kMax = std::numeric_limits<double>::max();

// The scene's settings ("settings").
template <class V, class G>
void ForEachSettingsKey(V& v, G& g) {
  v.Vec3("settings.q_leader", g.q_leader, -kMax, kMax);
  v.Vec3("settings.r_leader", g.r_leader, -kMax, kMax);
  v.Vec3("settings.q_follower", g.q_follower, -kMax, kMax);
  v.Vec3("settings.r_follower", g.r_follower, -kMax, kMax);
  v.Vec3("settings.c", g.c, -kMax, kMax);
  v.Vec3("settings.d", g.d, -kMax, kMax);
  v.Num("settings.weight_scale", g.weight_scale, -kMax, kMax);
  v.Vec3("settings.chi0", g.chi0, -kMax, kMax);
  v.Str("settings.chi0_start", g.chi0_start);
  v.Str("settings.integrator", g.integrator);
  v.Num("settings.rtol", g.rtol, 0, 1);
  v.Num("settings.tolerance", g.tolerance, -kMax, kMax);
  v.Int("settings.max_iterations", g.max_iterations, 0, 1e15);
  v.Str("settings.limiter", g.limiter);
  v.Num("settings.dv_max_mps", g.dv_max_mps, -kMax, kMax);
  v.Vec3("settings.kp", g.kp, -kMax, kMax);
  v.Vec3("settings.kd", g.kd, -kMax, kMax);
  v.Vec3("settings.actuator_tau_s", g.actuator_tau_s, -kMax, kMax);
  v.Num("settings.altitude_m", g.altitude_m, -kMax, kMax);
  v.Vec3("settings.cruise_velocity_mps", g.cruise_velocity_mps, -kMaxSpeed_mps, kMaxSpeed_mps);
}

// What the run found: status, assignment, w, separation, trim, Algorithm 1.
template <class V, class S>
void ForEachOutcomeKey(V& v, S& s) {
  v.Str("scene", s.scene);
  v.Str("description", s.description);
  v.Str("status", s.status);
  v.Str("status_message", s.status_message);
  v.Num("t_stop_s", s.t_stop_s, -kMaxAbsTime_s, kMaxAbsTime_s);
  v.Str("leader", s.leader);
  v.Slots("assignment", s.assignment);
  v.Num("assignment_cost_m", s.assignment_cost_m, 0, 1e12);
  v.Bool("assignment_pinned", s.assignment_pinned);
  v.Str("assignment_solver", s.assignment_solver);
  v.Str("optimal_leader", s.optimal_leader);
  v.Slots("optimal_assignment", s.optimal_assignment);
  v.Num("optimal_assignment_cost_m", s.optimal_assignment_cost_m, 0, 1e12);
  v.Vec3List("slots_m", s.slots_m, -kMaxAbsPosition_m, kMaxAbsPosition_m);
  v.Vec3("w0_m2", s.w0_m2, 0, kMaxW_m2);
  v.Num("converged_w_m2", s.converged_w_m2, 1e-12, kMaxW_m2);
  v.NullableNum("t_converged_s", s.t_converged_s, -kMaxAbsTime_s, kMaxAbsTime_s);
  v.NullableNum("t_converged_1m2_s", s.t_converged_1m2_s, -kMaxAbsTime_s, kMaxAbsTime_s);
  v.NullableVec3("w_final_m2", s.w_final_m2, 0, kMaxW_m2);
  v.Num("min_separation_m", s.min_separation_m, 0, 1e12);
  v.Num("min_separation_t_s", s.min_separation_t_s, -kMaxAbsTime_s, kMaxAbsTime_s);
  v.Object("trim");
  v.Num("trim.alpha_deg", s.trim.alpha_deg, -360, 360);
  v.Num("trim.thrust_N", s.trim.thrust_N, -kMaxAbsThrust_N, kMaxAbsThrust_N);
  v.Num("trim.V_mps", s.trim.V_mps, 0, kMaxSpeed_mps);
  v.Num("trim.residual_mps2", s.trim.residual_mps2, -kMax, kMax);
  v.Object("pi_iterations");
  v.Num("pi_iterations.mean", s.pi_iterations_mean, 0, 1e9);
  v.Int("pi_iterations.max", s.pi_iterations_max, 0, 1e9);
  v.Int("pi_unconverged_calls", s.pi_unconverged_calls, 0, 1e15);
  v.Int("sng_calls", s.sng_calls, 0, 1e15);
  v.Num("input_saturation_fraction", s.input_saturation_fraction, 0, 1);
}

// How the run was set up: limits, frames, airframe, settings, integrator.
template <class V, class S>
void ForEachSetupKey(V& v, S& s) {
  v.Object("input_limits");
  v.Num("input_limits.thrust_min_N", s.input_limits.thrust_min_N, -kMaxAbsThrust_N, kMaxAbsThrust_N);
  v.Num("input_limits.thrust_max_N", s.input_limits.thrust_max_N, -kMaxAbsThrust_N, kMaxAbsThrust_N);
  v.Num("input_limits.alpha_min_deg", s.input_limits.alpha_min_deg, -360, 360);
  v.Num("input_limits.alpha_max_deg", s.input_limits.alpha_max_deg, -360, 360);
  v.Num("input_limits.bank_max_deg", s.input_limits.bank_max_deg, 0, 360);
  v.Object("relative_frame");
  v.Vec3("relative_frame.origin_m", s.relative_origin_m, -kMaxAbsPosition_m, kMaxAbsPosition_m);
  v.Vec3("relative_frame.velocity_mps", s.relative_velocity_mps, -kMaxSpeed_mps, kMaxSpeed_mps);
  v.Object("airframe");
  v.Num("airframe.length_m", s.length_m, 0.01, 1000);
  v.Num("airframe.semi_span_m", s.semi_span_m, 0.01, 1000);
  v.Num("airframe.cg_fraction", s.cg_fraction, 0, 1);
  v.Str("scene_source", s.scene_source);
  v.Object("settings");
  ForEachSettingsKey(v, s.settings);
  v.Num("t_end_s", s.t_end_s, 0, kMaxAbsTime_s);
  v.Num("control_rate_hz", s.control_rate_hz, 0, 1e9);
  v.Num("output_rate_hz", s.output_rate_hz, 0, 1e9);
  v.Num("wall_time_s", s.wall_time_s, 0, 1e12);
  v.Object("integrator");
  v.Str("integrator.method", s.integrator_method);
  v.Int("integrator.steps", s.integrator_steps, 0, 1e18);
  v.Int("integrator.rhs_evals", s.integrator_rhs_evals, 0, 1e18);
  v.Object("cvode");
  v.Int("cvode.steps", s.cvode_steps, 0, 1e18);
  v.Int("cvode.rhs_evals", s.cvode_rhs_evals, 0, 1e18);
  v.Strings("command", s.command);
}

// The air, the safety filter and the controller, and what the filter did.
template <class V, class S>
void ForEachAirAndSafetyKey(V& v, S& s) {
  v.Strings("min_separation_pair", s.min_separation_pair);
  v.Num("safety_active_fraction", s.safety_active_fraction, 0, 1);
  v.Int("safety_infeasible_samples", s.safety_infeasible_samples, 0, 1e18);
  v.Object("atmosphere");
  v.Vec3("atmosphere.wind_steady_mps", s.atmosphere.wind_steady_mps, -1e3, 1e3);
  v.Str("atmosphere.wind_shear", s.atmosphere.wind_shear);
  v.Num("atmosphere.wind_z0_m", s.atmosphere.wind_z0_m, 0, 1e3);
  v.Num("atmosphere.ground_altitude_m", s.atmosphere.ground_altitude_m, -kMaxAbsPosition_m, kMaxAbsPosition_m);
  v.Str("atmosphere.turbulence_model", s.atmosphere.turbulence_model);
  v.Num("atmosphere.turbulence_w20_mps", s.atmosphere.turbulence_w20_mps, 0, 1e3);
  v.Str("atmosphere.turbulence_field", s.atmosphere.turbulence_field);
  v.Int("atmosphere.turbulence_seed", s.atmosphere.turbulence_seed, 0, 9.2e18);
  v.NumList("atmosphere.gust_start_s", s.atmosphere.gust_start_s, -kMaxAbsTime_s, kMaxAbsTime_s);
  v.NumList("atmosphere.gust_length_m", s.atmosphere.gust_length_m, 0, 1e9);
  v.Vec3List("atmosphere.gust_amplitude_mps", s.atmosphere.gust_amplitude_mps, -1e3, 1e3);
  v.Object("safety");
  v.Bool("safety.enabled", s.safety.enabled);
  v.Num("safety.min_distance_m", s.safety.min_distance_m, 0, 1e9);
  v.Num("safety.sensing_radius_m", s.safety.sensing_radius_m, 0, 1e9);
  v.Num("safety.alpha1_per_s", s.safety.alpha1_per_s, 0, 1e9);
  v.Num("safety.alpha2_per_s", s.safety.alpha2_per_s, 0, 1e9);
  v.Num("safety.tau_v_s", s.safety.tau_v_s, 0, 1e9);
  v.Num("safety.leader_share", s.safety.leader_share, 0, 1);
  v.Num("safety.stall_margin_mps", s.safety.stall_margin_mps, 0, 1e9);
  v.Object("controller");
  v.Str("controller.kind", s.controller_kind);
  v.Num("controller.gain_per_s", s.controller_gain_per_s, 0, 1e9);
}

// Every key of summary.json, once, in the order the reader checks them: its
// member, its JSON type (the visitor's method) and its range. Dotted keys
// are members of an object key listed before them.
template <class V, class S>
void ForEachKey(V& v, S& s) {
  ForEachOutcomeKey(v, s);
  ForEachSetupKey(v, s);
  ForEachAirAndSafetyKey(v, s);
}

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// Writes the members that hold a value.
class Writer {
 public:
  json doc = json::object();

  void Object(const char*) {}  // made when a member is written into it
  void Str(const char* k, const std::optional<std::string>& v) { Put(k, v, [](const std::string& x) { return json(ValidUtf8(x)); }); }
  void Num(const char* k, const std::optional<double>& v, double, double) { Put(k, v, [](double x) { return json(x); }); }
  void Int(const char* k, const std::optional<long long>& v, double, double) { Put(k, v, [](long long x) { return json(x); }); }
  void Bool(const char* k, const std::optional<bool>& v) { Put(k, v, [](bool x) { return json(x); }); }
  void Vec3(const char* k, const std::optional<Eigen::Vector3d>& v, double, double) { Put(k, v, Vec); }
  void NullableNum(const char* k, const Nullable<double>& v, double, double) {
    Put(k, v, [](const std::optional<double>& x) { return x ? json(*x) : json(nullptr); });
  }
  void NullableVec3(const char* k, const Nullable<Eigen::Vector3d>& v, double, double) {
    Put(k, v, [](const std::optional<Eigen::Vector3d>& x) { return x ? Vec(*x) : json(nullptr); });
  }
  void Vec3List(const char* k, const std::optional<std::vector<Eigen::Vector3d>>& v, double, double) {
    Put(k, v, [](const std::vector<Eigen::Vector3d>& x) {
      json a = json::array();
      for (const auto& d : x) a.push_back(Vec(d));
      return a;
    });
  }
  void Slots(const char* k, const std::optional<SlotMap>& v) {
    Put(k, v, [](const SlotMap& x) {
      json m = json::object();
      for (const auto& [id, slot] : x) m[ValidUtf8(id)] = slot;
      return m;
    });
  }
  void NumList(const char* k, const std::optional<std::vector<double>>& v, double, double) {
    Put(k, v, [](const std::vector<double>& x) { return json(x); });
  }
  void Strings(const char* k, const std::optional<std::vector<std::string>>& v) {
    Put(k, v, [](const std::vector<std::string>& x) {
      json a = json::array();
      for (const std::string& s : x) a.push_back(ValidUtf8(s));
      return a;
    });
  }

 private:
  template <class T, class F>
  void Put(const std::string& key, const std::optional<T>& v, F to_json) {
    if (!v) return;
    const size_t dot = key.find('.');
    if (dot == std::string::npos) {
      doc[key] = to_json(*v);
    } else {
      doc[key.substr(0, dot)][key.substr(dot + 1)] = to_json(*v);
    }
  }
};

// ---- reading ----

[[noreturn]] void Fail(const fs::path& f, size_t line, std::string_view key, const std::string& why) {
  throw RunFolderError(f.string() + ":" + std::to_string(line) + ": " + std::string(key) + ": " + why);
}

// The 1-based line of byte pos in text.
size_t LineAt(const std::string& text, size_t pos) {
  return static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<long>(std::min(pos, text.size())), '\n')) + 1;
}

// Where quoted (a key with its quotes) next appears as a key, followed by
// ':', at or after from; npos if nowhere.
size_t FindKey(const std::string& text, const std::string& quoted, size_t from) {
  for (size_t p = text.find(quoted, from); p != std::string::npos; p = text.find(quoted, p + 1)) {
    size_t q = p + quoted.size();
    while (q < text.size() && std::isspace(static_cast<unsigned char>(text[q]))) ++q;
    if (q < text.size() && text[q] == ':') return p;
  }
  return std::string::npos;
}

// Byte offset of a dotted key's first occurrence in the JSON text (npos if
// not found): JSON parsers do not keep positions, so the key is found in
// the text, each part after the one before.
size_t PosOfKey(const std::string& text, const std::string& dotted) {
  size_t pos = 0, start = 0;
  for (;;) {
    const size_t dot = dotted.find('.', start);
    pos = FindKey(text, "\"" + dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start) + "\"", pos);
    if (pos == std::string::npos || dot == std::string::npos) return pos;
    start = dot + 1;
  }
}

// Line of a dotted key's first occurrence (0 if not found).
size_t LineOfKey(const std::string& text, const std::string& dotted) {
  const size_t pos = PosOfKey(text, dotted);
  return pos == std::string::npos ? 0 : LineAt(text, pos);
}

std::string TypeName(const json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return v.type_name();
}

// Checks each known key of a parsed document and reads it into its member.
class Reader {
 public:
  Reader(const json& doc, const std::string& text, const fs::path& file) : doc_(doc), text_(text), file_(file) {}

  void Object(const char* k) {
    if (const json* v = Find(k); v && !v->is_object()) Bad(k, "expected an object, got " + TypeName(*v));
  }
  void Str(const char* k, std::optional<std::string>& out) {
    if (const json* v = Find(k)) {
      if (!v->is_string()) Bad(k, "expected a string, got " + TypeName(*v));
      out = v->get<std::string>();
    }
  }
  void Num(const char* k, std::optional<double>& out, double lo, double hi) {
    if (const json* v = Find(k)) out = Number(k, *v, "a number", lo, hi, "");
  }
  void Int(const char* k, std::optional<long long>& out, double lo, double hi) {
    if (const json* v = Find(k)) {
      if (!v->is_number_integer()) Bad(k, "expected an integer, got " + TypeName(*v));
      Number(k, *v, "an integer", lo, hi, "");
      out = v->get<long long>();
    }
  }
  void Bool(const char* k, std::optional<bool>& out) {
    if (const json* v = Find(k)) {
      if (!v->is_boolean()) Bad(k, "expected true or false, got " + TypeName(*v));
      out = v->get<bool>();
    }
  }
  void Vec3(const char* k, std::optional<Eigen::Vector3d>& out, double lo, double hi) {
    if (const json* v = Find(k)) out = Vector(k, *v, lo, hi, "");
  }
  void NullableNum(const char* k, Nullable<double>& out, double lo, double hi) {
    if (const json* v = Find(k)) {
      out = v->is_null() ? std::optional<double>() : Number(k, *v, "a number or null", lo, hi, "");
    }
  }
  void NullableVec3(const char* k, Nullable<Eigen::Vector3d>& out, double lo, double hi) {
    if (const json* v = Find(k)) out = v->is_null() ? std::optional<Eigen::Vector3d>() : Vector(k, *v, lo, hi, "");
  }
  void Vec3List(const char* k, std::optional<std::vector<Eigen::Vector3d>>& out, double lo, double hi) {
    const json* v = Find(k);
    if (!v) return;
    if (!v->is_array()) Bad(k, "expected an array of [x, y, z] arrays, got " + TypeName(*v));
    out.emplace();
    for (size_t i = 0; i < v->size(); ++i) out->push_back(Vector(k, (*v)[i], lo, hi, " (entry " + std::to_string(i + 1) + ")"));
  }
  void Slots(const char* k, std::optional<SlotMap>& out) {
    const json* v = Find(k);
    if (!v) return;
    if (!v->is_object()) Bad(k, "expected an object of UAV id to slot number (0 for the leader), got " + TypeName(*v));
    out.emplace();
    for (auto it = v->begin(); it != v->end(); ++it) {
      if (!it.value().is_number_integer() || it.value().get<long long>() < 0 || it.value().get<long long>() > 1000000) {
        Bad(k, "UAV " + it.key() + ": expected a slot number >= 0, got " + it.value().dump());
      }
      (*out)[it.key()] = it.value().get<long long>();
    }
  }
  void NumList(const char* k, std::optional<std::vector<double>>& out, double lo, double hi) {
    const json* v = Find(k);
    if (!v) return;
    if (!v->is_array()) Bad(k, "expected an array of numbers, got " + TypeName(*v));
    out.emplace();
    for (size_t i = 0; i < v->size(); ++i) out->push_back(Number(k, (*v)[i], "a number", lo, hi, " (entry " + std::to_string(i + 1) + ")"));
  }
  void Strings(const char* k, std::optional<std::vector<std::string>>& out) {
    const json* v = Find(k);
    if (!v) return;
    if (!v->is_array()) Bad(k, "expected an array of strings, got " + TypeName(*v));
    out.emplace();
    for (const auto& s : *v) {
      if (!s.is_string()) Bad(k, "expected an array of strings, got an entry that is " + TypeName(s));
      out->push_back(s.get<std::string>());
    }
  }

 private:
  // The value of a key, or null when it (or, for a dotted key, its parent
  // object) is absent. A member is read only when its parent is an object.
  const json* Find(const std::string& key) const {
    const size_t dot = key.find('.');
    if (dot == std::string::npos) return doc_.contains(key) ? &doc_[key] : nullptr;
    const std::string parent = key.substr(0, dot), child = key.substr(dot + 1);
    if (!doc_.contains(parent) || !doc_[parent].is_object() || !doc_[parent].contains(child)) return nullptr;
    return &doc_[parent][child];
  }
  [[noreturn]] void Bad(const std::string& key, const std::string& why) const { Fail(file_, LineOfKey(text_, key), key, why); }
  double Number(const std::string& key, const json& x, const char* expected, double lo, double hi, const std::string& where) const {
    if (!x.is_number()) Bad(key, std::string("expected ") + expected + ", got " + TypeName(x) + where);
    const double d = x.get<double>();
    if (!std::isfinite(d) || d < lo || d > hi) {
      Bad(key, FormatNumber(d) + " is outside [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]" + where);
    }
    return d;
  }
  Eigen::Vector3d Vector(const std::string& key, const json& x, double lo, double hi, const std::string& where) const {
    if (!x.is_array() || x.size() != 3) Bad(key, "expected an array of 3 numbers, got " + TypeName(x) + where);
    Eigen::Vector3d v;
    for (size_t i = 0; i < 3; ++i) {
      if (!x[i].is_number()) {
        Bad(key, "expected an array of 3 numbers, component " + std::to_string(i + 1) + " is " + TypeName(x[i]) + where);
      }
      v[static_cast<int>(i)] = Number(key, x[i], "a number", lo, hi, where);
    }
    return v;
  }

  const json& doc_;
  const std::string& text_;
  const fs::path& file_;
};

// A key given twice in one object: JSON leaves the meaning open (nlohmann
// keeps the last), so it is refused, with the line of the second.
class DuplicateKeyFinder {
 public:
  bool operator()(int depth, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) keys_at_depth_.emplace_back();
    if (event == json::parse_event_t::object_end && !keys_at_depth_.empty()) keys_at_depth_.pop_back();
    if (event == json::parse_event_t::key && duplicate.empty() && !keys_at_depth_.empty()) {
      const std::string key = parsed.get<std::string>();
      key_path_.resize(static_cast<size_t>(std::max(depth, 1)));
      key_path_.back() = key;
      if (!keys_at_depth_.back().insert(key).second) {
        duplicate = key;
        for (const std::string& k : key_path_) {
          if (!k.empty()) duplicate_path += (duplicate_path.empty() ? "" : ".") + k;
        }
      }
    }
    return true;
  }
  std::string duplicate, duplicate_path;  ///< the first key given twice, and its dotted path

 private:
  std::vector<std::set<std::string>> keys_at_depth_;
  std::vector<std::string> key_path_;  // the key at each depth
};

[[noreturn]] void FailDuplicate(const std::string& text, const fs::path& file, const DuplicateKeyFinder& d) {
  // The lines of the key's first two occurrences as a key, from where its
  // object's path first appears in the text.
  std::vector<size_t> lines;
  const std::string quoted = json(d.duplicate).dump();
  const size_t first = PosOfKey(text, d.duplicate_path);
  for (size_t p = first == std::string::npos ? FindKey(text, quoted, 0) : first; p != std::string::npos && lines.size() < 2;
       p = FindKey(text, quoted, p + 1)) {
    lines.push_back(LineAt(text, p));
  }
  const std::string where =
      lines.size() == 2 ? " (lines " + std::to_string(lines[0]) + " and " + std::to_string(lines[1]) + ")" : std::string();
  Fail(file, lines.empty() ? 1 : lines.back(), ValidUtf8(d.duplicate), "the key appears twice in one object" + where + "; give it once");
}

json ParseJson(const std::string& text, const fs::path& file) {
  DuplicateKeyFinder duplicates;
  json j;
  try {
    j = json::parse(text, [&](int depth, json::parse_event_t e, json& parsed) { return duplicates(depth, e, parsed); });
  } catch (const json::parse_error& e) {
    const size_t byte = std::min<size_t>(e.byte, text.size());
    std::string why = e.what();
    const size_t colon = why.find("syntax error");
    Fail(file, LineAt(text, byte ? byte - 1 : 0), "summary", colon == std::string::npos ? why : "JSON " + why.substr(colon));
  } catch (const json::out_of_range& e) {
    // A number beyond a double's range ("number overflow parsing '1e999'"):
    // name it and its line.
    std::string why = e.what(), number;
    if (const size_t q = why.find('\''); q != std::string::npos) number = why.substr(q + 1, why.find('\'', q + 1) - q - 1);
    const size_t at = number.empty() ? std::string::npos : text.find(number);
    Fail(file, at == std::string::npos ? 1 : LineAt(text, at), "summary", "the number " + number + " is outside the range of a double");
  }
  if (!duplicates.duplicate.empty()) FailDuplicate(text, file, duplicates);
  if (!j.is_object()) Fail(file, 1, "summary", "expected a JSON object, got " + TypeName(j));
  return j;
}

// What summary.json says of the formation must be what trajectory.csv shows.
void CheckAgainstTrajectory(const RunSummary& s, const std::string& text, const fs::path& file,
                            const std::vector<UavRole>& roles) {
  if (s.status && *s.status != "completed" && *s.status != "envelope_exit" && *s.status != "integrator_failure") {
    Fail(file, LineOfKey(text, "status"), "status", "\"" + *s.status + "\" is not completed, envelope_exit or integrator_failure");
  }
  const auto leader = std::find_if(roles.begin(), roles.end(), [](const UavRole& r) { return r.leader; });
  if (s.leader && leader != roles.end() && *s.leader != leader->id) {
    Fail(file, LineOfKey(text, "leader"), "leader", "\"" + *s.leader + "\", but the leader in trajectory.csv is " + leader->id);
  }
  for (const auto& [key, map] : {std::pair{"assignment", &s.assignment}, std::pair{"optimal_assignment", &s.optimal_assignment}}) {
    if (!*map) continue;
    for (const auto& entry : **map) {
      const std::string& id = entry.first;
      const bool known = std::any_of(roles.begin(), roles.end(), [&](const UavRole& r) { return r.id == id; });
      if (!known) Fail(file, LineOfKey(text, key), key, "UAV " + id + " is not in trajectory.csv");
    }
  }
  if (!s.assignment) return;
  for (const UavRole& r : roles) {
    const auto it = s.assignment->find(r.id);
    if (it != s.assignment->end() && it->second != r.slot) {
      Fail(file, LineOfKey(text, "assignment"), "assignment",
           "UAV " + r.id + " has slot " + std::to_string(it->second) + ", but slot " + std::to_string(r.slot) +
               " in trajectory.csv");
    }
  }
}

// A value for people: numbers as %g, arrays as [a, b, c], strings as they are.
std::string Shown(const json& v) {
  if (v.is_number()) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v.get<double>());
    return b;
  }
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array()) {
    std::string o = "[";
    for (size_t i = 0; i < v.size(); ++i) o += (i ? ", " : "") + Shown(v[i]);
    return o + "]";
  }
  return v.dump();
}

}  // namespace

std::string SummaryJson(const RunSummary& s) {
  Writer w;
  ForEachKey(w, s);
  return w.doc.dump(2) + "\n";
}

RunSummary ParseSummary(const std::string& text, const fs::path& file, const std::vector<UavRole>& roles) {
  const json j = ParseJson(text, file);
  RunSummary s;
  Reader r(j, text, file);
  ForEachKey(r, s);
  CheckAgainstTrajectory(s, text, file, roles);
  return s;
}

std::vector<SettingEntry> SettingEntries(const SettingsSummary& settings) {
  RunSummary s;
  s.settings = settings;
  Writer w;
  ForEachKey(w, s);
  std::vector<SettingEntry> out;
  if (!w.doc.contains("settings")) return out;
  for (auto it = w.doc["settings"].begin(); it != w.doc["settings"].end(); ++it) {
    out.push_back({it.key(), it.value().dump(), Shown(it.value())});
  }
  return out;
}

}  // namespace uavform::run
