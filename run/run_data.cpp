#include "run/run_data.hpp"
#include "io/bad_input.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>
#include <unordered_map>

#include "io/read_file.hpp"
#include "run/line_reader.hpp"
#include "run/number_text.hpp"
#include "run/run_writer.hpp"
#include "run/schema.hpp"

namespace uavform::run {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const fs::path& f, size_t line, std::string_view key, const std::string& why) {
  throw RunFolderError(f.string() + ":" + std::to_string(line) + ": " + std::string(key) + ": " + why);
}

std::string Shown(std::string_view s) {
  std::string o = "\"";
  // Bytes that are not UTF-8 are shown as \xHH, so the message is text.
  for (char c : ValidUtf8(s.substr(0, 40))) o += (static_cast<unsigned char>(c) < 0x20) ? '?' : c;
  if (s.size() > 40) o += "...";
  return o + "\"";
}

// The columns of a header line, by name.
struct Header {
  std::vector<std::string> names;
  int Find(std::string_view name) const {
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

Header ReadHeader(LineReader& in, const fs::path& f) {
  std::string_view line;
  if (!in.Next(line)) Fail(f, 1, "header", "the file is empty");
  if (line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // a UTF-8 byte-order mark (spreadsheets write one)
  Header h;
  size_t start = 0;
  for (;;) {
    const size_t c = line.find(',', start);
    const std::string_view name = line.substr(start, c == std::string_view::npos ? std::string_view::npos : c - start);
    if (name.empty()) Fail(f, 1, "header", "column " + std::to_string(h.names.size() + 1) + " has no name");
    if (h.Find(name) >= 0) Fail(f, 1, name, "the column appears twice");
    h.names.emplace_back(name);
    if (c == std::string_view::npos) break;
    start = c + 1;
  }
  return h;
}

// Column positions of a schema's columns in a file (-1: absent).
template <size_t N>
std::array<int, N> Locate(const Header& h, const std::array<std::string_view, N>& columns, int required, const fs::path& f) {
  std::array<int, N> at{};
  for (size_t i = 0; i < N; ++i) {
    at[i] = h.Find(columns[i]);
    if (at[i] < 0 && static_cast<int>(i) < required) Fail(f, 1, columns[i], "missing column");
  }
  return at;
}

// The optional columns from `first` on: all present or all absent.
template <size_t N>
bool AllOrNone(const std::array<int, N>& at, int first, const std::array<std::string_view, N>& columns, const fs::path& f) {
  int present = 0;
  for (size_t i = first; i < N; ++i) present += at[i] >= 0;
  if (present == 0) return false;
  if (present != static_cast<int>(N) - first) {
    for (size_t i = first; i < N; ++i) {
      if (at[i] < 0) {
        Fail(f, 1, columns[i], "missing column (the columns " + std::string(columns[first]) + " to " +
                                   std::string(columns[N - 1]) + " come all together or not at all)");
      }
    }
  }
  return true;
}

// One row's fields, checked as they are read.
class Row {
 public:
  Row(const fs::path& f, size_t line, const std::string_view* fields) : f_(f), line_(line), fields_(fields) {}
  std::string_view Text(int col) const { return fields_[col]; }
  double Number(int col, std::string_view name, double lo, double hi) const {
    const std::string_view s = fields_[col];
    const std::optional<double> v = ParseDouble(s);
    if (!v) Fail(f_, line_, name, Shown(s) + " is not a number");
    if (!std::isfinite(*v)) Fail(f_, line_, name, "the value " + std::string(s) + " is not finite");
    if (*v < lo || *v > hi) Fail(f_, line_, name, FormatNumber(*v) + " is outside [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]");
    return *v;
  }
  long long Integer(int col, std::string_view name, long long lo, long long hi) const {
    const std::string_view s = fields_[col];
    const std::optional<long long> v = ParseInt(s);
    if (!v) Fail(f_, line_, name, Shown(s) + " is not an integer");
    if (*v < lo || *v > hi) Fail(f_, line_, name, std::string(s) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return *v;
  }

 private:
  const fs::path& f_;
  size_t line_;
  const std::string_view* fields_;
};

// Splits a data line and checks its field count.
size_t Fields(std::string_view line, std::vector<std::string_view>& out, size_t ncols, const fs::path& f, size_t lineno,
              bool unterminated) {
  const size_t n = SplitFields(line, out.data(), out.size());
  if (n != ncols) {
    Fail(f, lineno, "row", "expected " + std::to_string(ncols) + " fields, got " + std::to_string(n) +
                                (unterminated ? " (truncated file?)" : ""));
  }
  return n;
}

// A text field written with CSV quotes by another program ("s1").
std::string_view Unquoted(std::string_view s) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"' && s.substr(1, s.size() - 2).find('"') == std::string_view::npos) {
    return s.substr(1, s.size() - 2);
  }
  return s;
}

double Lerp(double a, double b, double u) { return a + (b - a) * u; }

// ---- summary.json ----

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

enum class Kind { kString, kNumber, kNullableNumber, kInteger, kBool, kVec3, kNullableVec3, kVec3List, kSlotMap, kObject, kStrings };

struct KeyRule {
  const char* key;
  Kind kind;
  double lo = -std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::max();
};

// Every key uavform writes, with its type; all optional (other programs may
// write fewer), unknown keys are ignored.
const KeyRule kSummaryRules[] = {
    {"scene", Kind::kString},
    {"description", Kind::kString},
    {"status", Kind::kString},
    {"status_message", Kind::kString},
    {"t_stop_s", Kind::kNumber, -kMaxAbsTime_s, kMaxAbsTime_s},
    {"leader", Kind::kString},
    {"assignment", Kind::kSlotMap},
    {"assignment_cost_m", Kind::kNumber, 0, 1e12},
    {"assignment_pinned", Kind::kBool},
    {"assignment_solver", Kind::kString},
    {"optimal_leader", Kind::kString},
    {"optimal_assignment", Kind::kSlotMap},
    {"optimal_assignment_cost_m", Kind::kNumber, 0, 1e12},
    {"slots_m", Kind::kVec3List, -kMaxAbsPosition_m, kMaxAbsPosition_m},
    {"w0_m2", Kind::kVec3, 0, kMaxW_m2},
    {"converged_w_m2", Kind::kNumber, 1e-12, kMaxW_m2},
    {"t_converged_s", Kind::kNullableNumber, -kMaxAbsTime_s, kMaxAbsTime_s},
    {"t_converged_1m2_s", Kind::kNullableNumber, -kMaxAbsTime_s, kMaxAbsTime_s},
    {"w_final_m2", Kind::kNullableVec3, 0, kMaxW_m2},
    {"min_separation_m", Kind::kNumber, 0, 1e12},
    {"min_separation_t_s", Kind::kNumber, -kMaxAbsTime_s, kMaxAbsTime_s},
    {"trim", Kind::kObject},
    {"trim.alpha_deg", Kind::kNumber, -360, 360},
    {"trim.thrust_N", Kind::kNumber, -kMaxAbsThrust_N, kMaxAbsThrust_N},
    {"trim.V_mps", Kind::kNumber, 0, kMaxSpeed_mps},
    {"trim.residual_mps2", Kind::kNumber},
    {"pi_iterations", Kind::kObject},
    {"pi_iterations.mean", Kind::kNumber, 0, 1e9},
    {"pi_iterations.max", Kind::kInteger, 0, 1e9},
    {"pi_unconverged_calls", Kind::kInteger, 0, 1e15},
    {"sng_calls", Kind::kInteger, 0, 1e15},
    {"input_saturation_fraction", Kind::kNumber, 0, 1},
    {"input_limits", Kind::kObject},
    {"input_limits.thrust_min_N", Kind::kNumber, -kMaxAbsThrust_N, kMaxAbsThrust_N},
    {"input_limits.thrust_max_N", Kind::kNumber, -kMaxAbsThrust_N, kMaxAbsThrust_N},
    {"input_limits.alpha_min_deg", Kind::kNumber, -360, 360},
    {"input_limits.alpha_max_deg", Kind::kNumber, -360, 360},
    {"input_limits.bank_max_deg", Kind::kNumber, 0, 360},
    {"relative_frame", Kind::kObject},
    {"relative_frame.origin_m", Kind::kVec3, -kMaxAbsPosition_m, kMaxAbsPosition_m},
    {"relative_frame.velocity_mps", Kind::kVec3, -kMaxSpeed_mps, kMaxSpeed_mps},
    {"airframe", Kind::kObject},
    {"airframe.length_m", Kind::kNumber, 0.01, 1000},
    {"airframe.semi_span_m", Kind::kNumber, 0.01, 1000},
    {"airframe.cg_fraction", Kind::kNumber, 0, 1},
    {"scene_source", Kind::kString},
    {"settings", Kind::kObject},
    {"settings.q_leader", Kind::kVec3},
    {"settings.r_leader", Kind::kVec3},
    {"settings.q_follower", Kind::kVec3},
    {"settings.r_follower", Kind::kVec3},
    {"settings.c", Kind::kVec3},
    {"settings.d", Kind::kVec3},
    {"settings.weight_scale", Kind::kNumber},
    {"settings.chi0", Kind::kVec3},
    {"settings.chi0_start", Kind::kString},
    {"settings.integrator", Kind::kString},
    {"settings.rtol", Kind::kNumber, 0, 1},
    {"settings.tolerance", Kind::kNumber},
    {"settings.max_iterations", Kind::kInteger, 0, 1e15},
    {"settings.limiter", Kind::kString},
    {"settings.dv_max_mps", Kind::kNumber},
    {"settings.kp", Kind::kVec3},
    {"settings.kd", Kind::kVec3},
    {"settings.actuator_tau_s", Kind::kVec3},
    {"settings.altitude_m", Kind::kNumber},
    {"settings.cruise_velocity_mps", Kind::kVec3, -kMaxSpeed_mps, kMaxSpeed_mps},
    {"t_end_s", Kind::kNumber, 0, kMaxAbsTime_s},
    {"control_rate_hz", Kind::kNumber, 0, 1e9},
    {"output_rate_hz", Kind::kNumber, 0, 1e9},
    {"wall_time_s", Kind::kNumber, 0, 1e12},
    {"integrator", Kind::kObject},
    {"integrator.method", Kind::kString},
    {"integrator.steps", Kind::kInteger, 0, 1e18},
    {"integrator.rhs_evals", Kind::kInteger, 0, 1e18},
    {"cvode", Kind::kObject},  // run folders written before the integrator could be chosen
    {"cvode.steps", Kind::kInteger, 0, 1e18},
    {"cvode.rhs_evals", Kind::kInteger, 0, 1e18},
    {"command", Kind::kStrings},
};

const char* Expected(Kind k) {
  switch (k) {
    case Kind::kString: return "a string";
    case Kind::kNumber: return "a number";
    case Kind::kNullableNumber: return "a number or null";
    case Kind::kInteger: return "an integer";
    case Kind::kBool: return "true or false";
    case Kind::kVec3: return "an array of 3 numbers";
    case Kind::kNullableVec3: return "an array of 3 numbers or null";
    case Kind::kVec3List: return "an array of [x, y, z] arrays";
    case Kind::kSlotMap: return "an object of UAV id to slot number (0 for the leader)";
    case Kind::kObject: return "an object";
    case Kind::kStrings: return "an array of strings";
  }
  return "?";
}

std::string TypeName(const nlohmann::json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return v.type_name();
}

void CheckSummary(const nlohmann::json& j, const std::string& text, const fs::path& f) {
  if (!j.is_object()) Fail(f, 1, "summary", "expected a JSON object, got " + TypeName(j));
  for (const KeyRule& r : kSummaryRules) {
    const std::string key = r.key;
    // Sub-keys are checked only when their parent is an object (checked first).
    const size_t dot = key.find('.');
    const nlohmann::json* v = nullptr;
    if (dot == std::string::npos) {
      if (!j.contains(key)) continue;
      v = &j[key];
    } else {
      const std::string parent = key.substr(0, dot), child = key.substr(dot + 1);
      if (!j.contains(parent) || !j[parent].is_object() || !j[parent].contains(child)) continue;
      v = &j[parent][child];
    }
    const size_t line = LineOfKey(text, key);
    auto bad = [&](const std::string& why) { Fail(f, line, key, why); };
    auto number = [&](const nlohmann::json& x, const std::string& where) {
      if (!x.is_number()) bad("expected " + std::string(Expected(r.kind)) + ", got " + TypeName(x) + where);
      const double d = x.get<double>();
      if (!std::isfinite(d) || d < r.lo || d > r.hi) bad(FormatNumber(d) + " is outside [" + FormatNumber(r.lo) + ", " + FormatNumber(r.hi) + "]" + where);
    };
    auto vec3 = [&](const nlohmann::json& x, const std::string& where) {
      if (!x.is_array() || x.size() != 3) bad("expected an array of 3 numbers, got " + TypeName(x) + where);
      for (size_t i = 0; i < 3; ++i) {
        if (!x[i].is_number()) {
          bad("expected an array of 3 numbers, component " + std::to_string(i + 1) + " is " + TypeName(x[i]) + where);
        }
        number(x[i], where);
      }
    };
    switch (r.kind) {
      case Kind::kString:
        if (!v->is_string()) bad("expected a string, got " + TypeName(*v));
        break;
      case Kind::kNumber: number(*v, ""); break;
      case Kind::kNullableNumber:
        if (!v->is_null()) number(*v, "");
        break;
      case Kind::kInteger:
        if (!v->is_number_integer()) bad("expected an integer, got " + TypeName(*v));
        number(*v, "");
        break;
      case Kind::kBool:
        if (!v->is_boolean()) bad("expected true or false, got " + TypeName(*v));
        break;
      case Kind::kVec3: vec3(*v, ""); break;
      case Kind::kNullableVec3:
        if (!v->is_null()) vec3(*v, "");
        break;
      case Kind::kVec3List:
        if (!v->is_array()) bad("expected an array of [x, y, z] arrays, got " + TypeName(*v));
        for (size_t i = 0; i < v->size(); ++i) vec3((*v)[i], " (entry " + std::to_string(i + 1) + ")");
        break;
      case Kind::kSlotMap:
        if (!v->is_object()) bad("expected " + std::string(Expected(r.kind)) + ", got " + TypeName(*v));
        for (auto it = v->begin(); it != v->end(); ++it) {
          if (!it.value().is_number_integer() || it.value().get<long long>() < 0 || it.value().get<long long>() > 1000000) {
            bad("UAV " + it.key() + ": expected a slot number >= 0, got " + it.value().dump());
          }
        }
        break;
      case Kind::kObject:
        if (!v->is_object()) bad("expected an object, got " + TypeName(*v));
        break;
      case Kind::kStrings:
        if (!v->is_array()) bad("expected an array of strings, got " + TypeName(*v));
        for (const auto& s : *v) {
          if (!s.is_string()) bad("expected an array of strings, got an entry that is " + TypeName(s));
        }
        break;
    }
  }
}

Eigen::Vector3d Vec3(const nlohmann::json& v) { return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()}; }

void ReadSummary(const fs::path& path, RunData& run) {
  std::string s;
  try {
    s = io::ReadWholeFile(path);  // "PATH: cannot read: REASON", a run-folder error here
  } catch (const std::exception& e) {
    throw RunFolderError(e.what());
  }
  nlohmann::json j;
  // A key twice in one object: JSON leaves the meaning open (nlohmann_json
  // keeps the last), so it is refused, with the line of the second.
  std::vector<std::set<std::string>> keys_at_depth;
  std::vector<std::string> key_path;  // the key at each depth, to find the duplicate's lines
  std::string duplicate, duplicate_path;
  const nlohmann::json::parser_callback_t no_duplicates = [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    if (event == nlohmann::json::parse_event_t::object_start) keys_at_depth.emplace_back();
    if (event == nlohmann::json::parse_event_t::object_end && !keys_at_depth.empty()) keys_at_depth.pop_back();
    if (event == nlohmann::json::parse_event_t::key && duplicate.empty() && !keys_at_depth.empty()) {
      const std::string key = parsed.get<std::string>();
      key_path.resize(static_cast<size_t>(std::max(depth, 1)));
      key_path.back() = key;
      if (!keys_at_depth.back().insert(key).second) {
        duplicate = key;
        for (const std::string& k : key_path) {
          if (!k.empty()) duplicate_path += (duplicate_path.empty() ? "" : ".") + k;
        }
      }
    }
    return true;
  };
  try {
    j = nlohmann::json::parse(s, no_duplicates);
  } catch (const nlohmann::json::parse_error& e) {
    const size_t byte = std::min<size_t>(e.byte, s.size());
    const size_t line = LineAt(s, byte ? byte - 1 : 0);
    std::string why = e.what();
    const size_t colon = why.find("syntax error");
    Fail(path, line, "summary", colon == std::string::npos ? why : "JSON " + why.substr(colon));
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond a double's range ("number overflow parsing '1e999'"):
    // name it and its line.
    std::string why = e.what(), number;
    if (const size_t q = why.find('\''); q != std::string::npos) number = why.substr(q + 1, why.find('\'', q + 1) - q - 1);
    const size_t at = number.empty() ? std::string::npos : s.find(number);
    const size_t line = at == std::string::npos ? 1 : LineAt(s, at);
    Fail(path, line, "summary", "the number " + number + " is outside the range of a double");
  }
  if (!duplicate.empty()) {
    // The lines of the key's first two occurrences as a key, from where its
    // object's path first appears in the text.
    std::vector<size_t> lines;
    const std::string quoted = nlohmann::json(duplicate).dump();
    const size_t first = PosOfKey(s, duplicate_path);
    for (size_t p = first == std::string::npos ? FindKey(s, quoted, 0) : first; p != std::string::npos && lines.size() < 2;
         p = FindKey(s, quoted, p + 1)) {
      lines.push_back(LineAt(s, p));
    }
    const size_t line = lines.empty() ? 1 : lines.back();
    Fail(path, line, ValidUtf8(duplicate), "the key appears twice in one object" +
                                               (lines.size() == 2 ? " (lines " + std::to_string(lines[0]) + " and " + std::to_string(lines[1]) + ")" : std::string()) +
                                               "; give it once");
  }
  CheckSummary(j, s, path);
  // What summary.json says of the formation must be what trajectory.csv shows.
  if (j.contains("status")) {
    const std::string st = j["status"];
    if (st != "completed" && st != "envelope_exit" && st != "integrator_failure") {
      Fail(path, LineOfKey(s, "status"), "status", "\"" + st + "\" is not completed, envelope_exit or integrator_failure");
    }
  }
  if (j.contains("leader")) {
    const std::string& csv_leader = run.uavs[run.leader_index()].id;
    if (j["leader"] != csv_leader) {
      Fail(path, LineOfKey(s, "leader"), "leader",
           "\"" + j["leader"].get<std::string>() + "\", but the leader in trajectory.csv is " + csv_leader);
    }
  }
  for (const char* key : {"assignment", "optimal_assignment"}) {
    if (!j.contains(key)) continue;
    for (auto it = j[key].begin(); it != j[key].end(); ++it) {
      const bool known = std::any_of(run.uavs.begin(), run.uavs.end(), [&](const UavTrack& t) { return t.id == it.key(); });
      if (!known) Fail(path, LineOfKey(s, key), key, "UAV " + it.key() + " is not in trajectory.csv");
    }
  }
  if (j.contains("assignment")) {
    for (const UavTrack& t : run.uavs) {
      if (j["assignment"].contains(t.id) && j["assignment"][t.id].get<long long>() != t.slot) {
        Fail(path, LineOfKey(s, "assignment"), "assignment",
             "UAV " + t.id + " has slot " + std::to_string(j["assignment"][t.id].get<long long>()) + ", but slot " +
                 std::to_string(t.slot) + " in trajectory.csv");
      }
    }
  }
  run.scene = j.value("scene", run.scene);
  if (j.contains("slots_m")) {
    for (const auto& d : j["slots_m"]) run.slots_m.push_back(Vec3(d));
  }
  if (j.contains("relative_frame")) {
    const auto& rf = j["relative_frame"];
    if (rf.contains("origin_m")) run.relative_origin_m = Vec3(rf["origin_m"]);
    if (rf.contains("velocity_mps")) run.relative_velocity_mps = Vec3(rf["velocity_mps"]);
  }
  if (j.contains("airframe")) {
    run.length_m = j["airframe"].value("length_m", run.length_m);
    run.semi_span_m = j["airframe"].value("semi_span_m", run.semi_span_m);
    run.cg_fraction = j["airframe"].value("cg_fraction", run.cg_fraction);
  }
  run.converged_w_m2 = j.value("converged_w_m2", run.converged_w_m2);
  if (j.contains("t_converged_s") && !j["t_converged_s"].is_null()) run.t_converged_s = j["t_converged_s"].get<double>();
  run.summary_json = std::move(s);
}

void ReadW(const fs::path& path, RunData& run) {
  LineReader in(path);
  const Header h = ReadHeader(in, path);
  const auto at = Locate(h, kWColumns, kWRequiredColumns, path);
  run.has_pi = AllOrNone(at, kWPiIterations, kWColumns, path);
  const size_t ncols = h.names.size();
  std::vector<std::string_view> raw(ncols);
  std::string_view line;
  std::array<std::string_view, kWColumnCount> f{};
  while (in.Next(line)) {
    if (line.empty()) continue;
    const size_t lineno = in.line_number();
    Fields(line, raw, ncols, path, lineno, in.last_line_unterminated());
    for (int c = 0; c < kWColumnCount; ++c) {
      if (at[c] >= 0) f[c] = raw[at[c]];
    }
    const Row row(path, lineno, f.data());
    const double t = row.Number(kWT, kWColumns[kWT], -kMaxAbsTime_s, kMaxAbsTime_s);
    if (!run.w_t_s.empty() && t <= run.w_t_s.back()) {
      Fail(path, lineno, "t_s", "time " + FormatNumber(t) + " does not increase (the row before is at " + FormatNumber(run.w_t_s.back()) + ")");
    }
    run.w_t_s.push_back(t);
    Eigen::Vector3d w;
    for (int a = 0; a < 3; ++a) w[a] = row.Number(kWX + a, kWColumns[kWX + a], 0, kMaxW_m2);
    run.w_m2.push_back(w);
    if (run.has_pi) {
      run.pi_iterations.push_back(static_cast<int>(row.Integer(kWPiIterations, kWColumns[kWPiIterations], 0, 1000000000)));
      run.pi_converged.push_back(static_cast<char>(row.Integer(kWPiConverged, kWColumns[kWPiConverged], 0, 1)));
      run.pi_delta_chi.push_back(row.Number(kWPiDeltaChi, kWColumns[kWPiDeltaChi], 0, std::numeric_limits<double>::max()));
      run.pi_hjb_residual.push_back(
          row.Number(kWPiHjbResidual, kWColumns[kWPiHjbResidual], 0, std::numeric_limits<double>::max()));
    }
  }
}

}  // namespace

int RunData::leader_index() const {
  for (size_t i = 0; i < uavs.size(); ++i) {
    if (uavs[i].leader) return static_cast<int>(i);
  }
  return 0;
}

RunData LoadTrajectoryCsv(const fs::path& csv) {
  LineReader in(csv);
  const Header h = ReadHeader(in, csv);
  const auto at = Locate(h, kTrajectoryColumns, kTrajectoryRequiredColumns, csv);
  RunData run;
  run.has_dv = AllOrNone(at, kTrajDvxRaw, kTrajectoryColumns, csv);
  const size_t ncols = h.names.size();
  std::vector<std::string_view> raw(ncols);
  std::array<std::string_view, kTrajectoryColumnCount> f{};

  // Rows come in blocks of one time; the first block defines the UAVs.
  std::unordered_map<std::string, int> index_of;
  std::vector<char> seen;          // per UAV, in the current block
  int in_block = 0;                // rows in the current block
  bool first_block = true;
  double block_t = 0;
  size_t block_line = 0;
  auto close_block = [&](size_t lineno) {
    if (first_block) return;
    if (in_block == static_cast<int>(run.uavs.size())) return;
    for (size_t u = 0; u < run.uavs.size(); ++u) {
      if (!seen[u]) {
        Fail(csv, lineno, "uav", "UAV " + run.uavs[u].id + " has no row at t = " + FormatNumber(block_t) + " s (rows from line " +
                                     std::to_string(block_line) + "; every time needs one row for every UAV)");
      }
    }
  };

  std::string_view line;
  size_t lineno = 1;
  size_t first_block_bytes = 0;  // the first time's rows, newlines included
  while (in.Next(line)) {
    lineno = in.line_number();
    if (line.empty()) continue;
    Fields(line, raw, ncols, csv, lineno, in.last_line_unterminated());
    for (int c = 0; c < kTrajectoryColumnCount; ++c) {
      if (at[c] >= 0) f[c] = raw[at[c]];
    }
    const Row row(csv, lineno, f.data());
    TrackSample s;
    s.t_s = row.Number(kTrajT, "t_s", -kMaxAbsTime_s, kMaxAbsTime_s);
    const std::string_view id = Unquoted(row.Text(kTrajUav));
    if (!IsUavId(id)) Fail(csv, lineno, "uav", Shown(id) + " is not a UAV id (" + kUavIdRule + ")");
    const std::string_view role = Unquoted(row.Text(kTrajRole));
    if (role != "leader" && role != "follower") Fail(csv, lineno, "role", "expected leader or follower, got " + Shown(role));
    const bool leader = role == "leader";
    const int slot = static_cast<int>(row.Integer(kTrajSlot, "slot", 0, 1000000));
    if (leader != (slot == 0)) {
      Fail(csv, lineno, "slot", leader ? "the leader's slot is 0, got " + std::to_string(slot)
                                       : "a follower's slot is 1 or more, got 0");
    }
    for (int a = 0; a < 3; ++a) {
      s.position_m[a] = row.Number(kTrajX + a, kTrajectoryColumns[kTrajX + a], -kMaxAbsPosition_m, kMaxAbsPosition_m);
    }
    s.V_mps = row.Number(kTrajV, "V_mps", 0, kMaxSpeed_mps);
    s.gamma_rad = row.Number(kTrajGamma, "gamma_rad", -kMaxAbsAngle_rad, kMaxAbsAngle_rad);
    s.psi_rad = row.Number(kTrajPsi, "psi_rad", -kMaxAbsHeading_rad, kMaxAbsHeading_rad);
    s.thrust_N = row.Number(kTrajThrust, "thrust_N", -kMaxAbsThrust_N, kMaxAbsThrust_N);
    s.alpha_rad = row.Number(kTrajAlpha, "alpha_rad", -kMaxAbsAngle_rad, kMaxAbsAngle_rad);
    s.sigma_rad = row.Number(kTrajSigma, "sigma_rad", -kMaxAbsAngle_rad, kMaxAbsAngle_rad);
    if (run.has_dv) {
      for (int a = 0; a < 3; ++a) {
        s.dv_raw_mps[a] = row.Number(kTrajDvxRaw + a, kTrajectoryColumns[kTrajDvxRaw + a], -kMaxAbsCommand_mps, kMaxAbsCommand_mps);
        s.dv_cmd_mps[a] = row.Number(kTrajDvxCmd + a, kTrajectoryColumns[kTrajDvxCmd + a], -kMaxAbsCommand_mps, kMaxAbsCommand_mps);
      }
    }

    // Which block does the row belong to?
    if (run.uavs.empty() || s.t_s != block_t) {
      if (!run.uavs.empty() && s.t_s < block_t) {
        Fail(csv, lineno, "t_s", "time goes backwards: " + FormatNumber(s.t_s) + " s after " + FormatNumber(block_t) + " s");
      }
      if (!run.uavs.empty() && first_block) {
        first_block = false;
        seen.assign(run.uavs.size(), 0);
        in_block = static_cast<int>(run.uavs.size());
        // Room for every time at once, estimated from the first block's
        // length: no copying of samples as they grow. At most
        // kMaxReservedBytes up front: blank lines or a sparse tail count in
        // the file's size but hold no samples (beyond it, the vectors grow).
        std::error_code ec;
        const auto bytes = fs::file_size(csv, ec);
        if (!ec && first_block_bytes > 0) {
          constexpr size_t kMaxReservedBytes = size_t{64} << 20;
          const size_t cap = kMaxReservedBytes / (run.uavs.size() * sizeof(TrackSample));
          const size_t times = std::min<size_t>(static_cast<size_t>(bytes / first_block_bytes) + 2, cap);
          for (UavTrack& t : run.uavs) t.samples.reserve(times);
        }
      }
      close_block(lineno);
      block_t = s.t_s;
      block_line = lineno;
      in_block = 0;
      std::fill(seen.begin(), seen.end(), 0);
    }
    int u;
    if (first_block) {
      const std::string key(id);
      if (index_of.count(key)) {
        Fail(csv, lineno, "uav", "UAV " + key + " has two rows at t = " + FormatNumber(s.t_s) + " s (lines " +
                                     std::to_string(block_line + index_of[key]) + " and " + std::to_string(lineno) + ")");
      }
      u = static_cast<int>(run.uavs.size());
      index_of.emplace(key, u);
      run.uavs.push_back({key, leader, slot, {}});
    } else {
      // Writers keep the order of the first block: try that first.
      if (in_block < static_cast<int>(run.uavs.size()) && run.uavs[in_block].id == id) {
        u = in_block;
      } else {
        const auto it = index_of.find(std::string(id));
        if (it == index_of.end()) {
          Fail(csv, lineno, "uav", "UAV " + std::string(id) + " has no row at the first time t = " +
                                       FormatNumber(run.uavs.front().samples.front().t_s) + " s (every time needs the same UAVs)");
        }
        u = it->second;
      }
      if (seen[u]) Fail(csv, lineno, "uav", "UAV " + std::string(id) + " has two rows at t = " + FormatNumber(s.t_s) + " s");
      seen[u] = 1;
      const UavTrack& t = run.uavs[u];
      if (t.leader != leader || t.slot != slot) {
        Fail(csv, lineno, leader != t.leader ? "role" : "slot",
             "UAV " + t.id + " was " + (t.leader ? "the leader" : "a follower in slot " + std::to_string(t.slot)) +
                 " in the rows before");
      }
    }
    ++in_block;
    if (first_block) first_block_bytes += line.size() + 1;
    run.uavs[u].samples.push_back(s);
  }
  if (run.uavs.empty()) Fail(csv, lineno, "row", "the file has a header but no samples");
  close_block(lineno);

  int leaders = 0;
  for (const auto& t : run.uavs) leaders += t.leader;
  if (leaders != 1) {
    Fail(csv, 2, "role", leaders == 0 ? "no UAV is the leader (exactly one row per time must have role leader)"
                                      : std::to_string(leaders) + " UAVs are leaders; a formation has one");
  }
  run.t_begin_s = run.uavs.front().samples.front().t_s;
  run.t_end_s = run.uavs.front().samples.back().t_s;
  // Without summary.json: the relative frame moves with the leader's initial velocity.
  const TrackSample& l0 = run.uavs[run.leader_index()].samples.front();
  run.relative_velocity_mps = l0.V_mps * Eigen::Vector3d(std::cos(l0.gamma_rad) * std::cos(l0.psi_rad),
                                                         std::cos(l0.gamma_rad) * std::sin(l0.psi_rad), 0.0);
  run.scene = csv.parent_path().filename().string();
  return run;
}

RunData LoadRunFolder(const fs::path& dir) {
  RunData run = LoadTrajectoryCsv(dir / kTrajectoryFile);
  std::error_code ec;
  if (fs::exists(dir / kSummaryFile, ec)) ReadSummary(dir / kSummaryFile, run);
  if (fs::exists(dir / kWFile, ec)) ReadW(dir / kWFile, run);
  return run;
}

Eigen::Vector3d RelativePosition(const RunData& run, const Eigen::Vector3d& p, double t) {
  return p - (run.relative_origin_m + t * run.relative_velocity_mps);
}

TrackSample SampleAt(const UavTrack& track, double t) {
  const auto& s = track.samples;
  if (t <= s.front().t_s) return s.front();
  if (t >= s.back().t_s) return s.back();
  const auto it = std::upper_bound(s.begin(), s.end(), t, [](double v, const TrackSample& x) { return v < x.t_s; });
  const TrackSample& b = *it;
  const TrackSample& a = *(it - 1);
  const double u = b.t_s > a.t_s ? (t - a.t_s) / (b.t_s - a.t_s) : 0.0;
  TrackSample r;
  r.t_s = t;
  r.position_m = a.position_m + u * (b.position_m - a.position_m);
  r.V_mps = Lerp(a.V_mps, b.V_mps, u);
  r.gamma_rad = Lerp(a.gamma_rad, b.gamma_rad, u);
  const double dpsi = std::remainder(b.psi_rad - a.psi_rad, 2 * M_PI);
  r.psi_rad = a.psi_rad + u * dpsi;
  r.thrust_N = Lerp(a.thrust_N, b.thrust_N, u);
  r.alpha_rad = Lerp(a.alpha_rad, b.alpha_rad, u);
  r.sigma_rad = Lerp(a.sigma_rad, b.sigma_rad, u);
  r.dv_raw_mps = a.dv_raw_mps + u * (b.dv_raw_mps - a.dv_raw_mps);
  r.dv_cmd_mps = a.dv_cmd_mps + u * (b.dv_cmd_mps - a.dv_cmd_mps);
  return r;
}

Eigen::Vector3d WAt(const RunData& run, double t) {
  if (run.w_t_s.empty()) return Eigen::Vector3d::Zero();
  if (t <= run.w_t_s.front()) return run.w_m2.front();
  if (t >= run.w_t_s.back()) return run.w_m2.back();
  const size_t k = std::upper_bound(run.w_t_s.begin(), run.w_t_s.end(), t) - run.w_t_s.begin();
  const double u = (t - run.w_t_s[k - 1]) / (run.w_t_s[k] - run.w_t_s[k - 1]);
  return run.w_m2[k - 1] + u * (run.w_m2[k] - run.w_m2[k - 1]);
}

}  // namespace uavform::run
