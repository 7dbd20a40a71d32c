#include "study/study_spec.hpp"
#include "io/bad_input.hpp"

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "io/read_file.hpp"
#include "sim/builtin_scenes.hpp"
#include "sim/scene_file.hpp"
#include "sim/toml_node.hpp"
#include "study/scene_edit.hpp"
#include "study/variants.hpp"

namespace uavform::study {

namespace fs = std::filesystem;

const char* ToString(Distribution d) {
  switch (d) {
    case Distribution::kUniform: return "uniform";
    case Distribution::kLogUniform: return "log_uniform";
    case Distribution::kNormal: return "normal";
    case Distribution::kJitterNormal: return "jitter_normal_m";
    case Distribution::kJitterUniform: return "jitter_uniform_m";
  }
  return "?";
}

long StudySpec::grid_points() const {
  long n = 1;
  for (const GridAxis& g : grid) n *= static_cast<long>(g.values.size());
  return n;
}

namespace {

constexpr long kMaxVariants = 100'000'000;
// The largest sd or half-width of a draw: far beyond every scene range (a
// variant beyond one is recorded as invalid), small enough that a draw
// never overflows to infinity.
constexpr double kMaxSpread = 1e12;

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void Fail(int line, const std::string& key, const std::string& why) const {
    throw StudyError(file_ + ":" + std::to_string(line) + ": " + key + ": " + why);
  }
  double Number(const toml::node& n, const std::string& key) const {
    if (!n.is_number()) Fail(LineOf(n), key, std::string("expected a number, got ") + TypeName(n));
    const double v = *n.value<double>();
    if (!std::isfinite(v)) Fail(LineOf(n), key, "must be finite, got " + FormatNumber(v));
    return v;
  }
  long long Integer(const toml::node& n, const std::string& key, long long lo, long long hi) const {
    if (!n.is_integer()) Fail(LineOf(n), key, std::string("expected an integer, got ") + TypeName(n));
    const long long v = *n.value<int64_t>();
    if (v < lo || v > hi) Fail(LineOf(n), key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
    return v;
  }
  std::string String(const toml::node& n, const std::string& key) const {
    if (!n.is_string()) Fail(LineOf(n), key, std::string("expected a string, got ") + TypeName(n));
    return *n.value<std::string>();
  }
  // A list of numbers, or a single number when allowed.
  std::vector<double> Numbers(const toml::node& n, const std::string& key) const {
    std::vector<double> v;
    if (const toml::array* a = n.as_array()) {
      for (const auto& e : *a) v.push_back(Number(e, key));
    } else {
      v.push_back(Number(n, key));
    }
    return v;
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// keep_by = ["t_converged", "min_separation"]: what `keep` saves, each once.
std::vector<std::string> KeepBy(const Reader& r, const toml::node& node) {
  const toml::array* a = node.as_array();
  if (!a) r.Fail(LineOf(node), "keep_by", std::string("expected an array of ") + kKeepByChoices + ", got " + TypeName(node));
  if (a->empty()) r.Fail(LineOf(node), "keep_by", std::string("give at least one of ") + kKeepByChoices);
  std::vector<std::string> out;
  for (const toml::node& e : *a) {
    const std::string v = r.String(e, "keep_by");
    if (!IsKeepByName(v)) {
      r.Fail(LineOf(e), "keep_by", "\"" + v + "\" is not one of " + kKeepByChoices);
    }
    if (std::find(out.begin(), out.end(), v) != out.end()) r.Fail(LineOf(e), "keep_by", "\"" + v + "\" is listed twice");
    out.push_back(v);
  }
  return out;
}

// Same rule as a scene's name: one plain path component.
std::optional<std::string> NameProblem(const std::string& name) {
  if (name.empty()) return "must not be empty";
  if (name.size() > 100) return "must be at most 100 characters";
  if (name == "." || name == "..") return "must not be \".\" or \"..\"";
  if (name[0] == '-') return "must not start with '-'";
  if (name[0] == '.') return "must not start with '.'";
  for (char c : name) {
    if (c == '/' || c == '\\') return "must be a plain name, without '/' or '\\'";
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return "must not contain control characters";
  }
  return std::nullopt;
}

// The base scene's text and a name for it, or why not.
void ResolveBase(StudySpec& s, const fs::path& dir, int line, const Reader& r) {
  if (auto text = BuiltinScene(s.base)) {
    s.base_text = std::string(*text);
    s.base_source = s.base + " (built-in)";
    return;
  }
  const fs::path p = fs::path(s.base).is_absolute() ? fs::path(s.base) : dir / s.base;
  if (const std::string why = io::WhyNotAFile(p); !why.empty()) r.Fail(line, "base", "cannot read " + p.string() + ": " + why);
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    std::string names;
    for (const auto& n : BuiltinSceneNames()) names += (names.empty() ? "" : ", ") + n;
    r.Fail(line, "base", "no built-in scene \"" + s.base + "\" and no file " + p.string() + " (built-in scenes: " + names + ")");
  }
  s.base_text = io::ReadWholeFile(p, "base scene");
  s.base_source = p.string();
}

// Checks one value of a key against the key's own range: the scene
// parser's reason when it refuses the value itself ("must be in [0.001, 300], got -1"), or
// nothing. A value that is in range but makes a derived quantity fail (no
// trim, K = 1 - N c d <= 0) is not the study's mistake: such variants are
// recorded as invalid.
std::optional<std::string> ValueProblem(const toml::table& base, const VariedKey& k, const std::vector<double>& value,
                                        const std::string& label = {}) {
  toml::table t = base;
  if (k.per_uav) {
    toml::array* a = detail::UavArray(t);
    if (!a) return std::string("the base scene has no [[uav]] tables");
    for (auto& u : *a) {
      if (u.is_table()) detail::SetValue(*u.as_table(), k.key.substr(4), k.kind, value);
    }
  } else if (IsCategorical(k.kind)) {
    detail::SetLabel(t, k.key, k.kind, label);
  } else {
    detail::SetValue(t, k.key, k.kind, value);
  }
  const auto p = detail::SceneProblem(detail::Format(t));
  if (!p) return std::nullopt;
  const std::string sub = k.per_uav ? k.key.substr(4) : k.key;
  const bool this_key = k.per_uav ? (p->key.rfind("uav[", 0) == 0 && p->key.find("]." + sub) != std::string::npos)
                                  : (p->key == k.key || p->key.rfind(k.key + "[", 0) == 0);
  // The value's own range ("must be in [lo, hi]"), not a relation to other
  // keys ("must be below the cruise speed", "K = 1 - N c d ..."), which only
  // some variants may break.
  bool range = false;
  for (const char* own : {"must be in [", "must be in (", "must be finite", "must be positive", "must not be negative",
                          "every component must", "must be \"", "must be an integer >= "}) {
    range = range || p->reason.rfind(own, 0) == 0;
  }
  if (this_key && range) return p->Text();
  return std::nullopt;
}

VariedKey KeyOf(const std::string& key, int line, const toml::table& base, const Reader& r, const std::string& where) {
  const detail::Probe p = detail::ProbeKey(base, key);
  if (!p.ok) r.Fail(line, where, "\"" + key + "\" is " + p.why);
  return {key, p.kind, key.rfind("uav.", 0) == 0, line};
}

std::string Shown(const std::vector<double>& v) {
  if (v.size() == 1) return FormatNumber(v[0]);
  return "[" + FormatNumber(v[0]) + ", " + FormatNumber(v[1]) + ", " + FormatNumber(v[2]) + "]";
}

// One value of a string or boolean grid key: its name, and its place.
void ReadLabel(const toml::node& e, GridAxis& axis, const std::string& where, const toml::table& base, const Reader& r) {
  std::string label;
  if (axis.key.kind == KeyKind::kBool) {
    if (!e.is_boolean()) r.Fail(LineOf(e), where, std::string("the key holds true or false, got ") + TypeName(e));
    label = *e.value<bool>() ? "true" : "false";
  } else {
    if (!e.is_string()) r.Fail(LineOf(e), where, std::string("the key holds a string, got ") + TypeName(e));
    label = *e.value<std::string>();
  }
  if (std::find(axis.labels.begin(), axis.labels.end(), label) != axis.labels.end()) {
    r.Fail(LineOf(e), where, "the value " + label + " is given twice");
  }
  if (auto why = ValueProblem(base, axis.key, {}, label)) r.Fail(LineOf(e), where, "value " + label + " makes the base scene invalid: " + *why);
  axis.values.push_back({static_cast<double>(axis.labels.size())});
  axis.labels.push_back(label);
}

// A [turbulence] or [safety] table turns its feature on. Varying one of its
// keys in a base scene without the table would write the table into every
// variant, and so switch the feature on unasked: the study must say so, by
// writing the table into the base scene or by varying the switch itself.
void CheckNoKeySwitchesAFeatureOn(const StudySpec& s, const toml::table& base, const Reader& r) {
  std::set<std::string> varied;
  std::vector<std::pair<const VariedKey*, std::string>> keys;
  for (const GridAxis& g : s.grid) keys.emplace_back(&g.key, "grid." + g.key.key);
  for (const RandomKey& k : s.random) keys.emplace_back(&k.key, "random." + k.key.key);
  for (const auto& [k, where] : keys) varied.insert(k->key);
  const struct {
    const char* table;
    const char* switch_key;
    const char* feature;
  } kSwitches[] = {{"turbulence", "turbulence.model", "Dryden turbulence"}, {"safety", "safety.enabled", "the safety filter"}};
  for (const auto& [k, where] : keys) {
    for (const auto& sw : kSwitches) {
      const std::string prefix = std::string(sw.table) + ".";
      if (k->key.rfind(prefix, 0) != 0 || k->key == sw.switch_key || base.contains(sw.table) || varied.count(sw.switch_key)) continue;
      r.Fail(k->line, where,
             "the base scene has no [" + std::string(sw.table) + "] table, so varying " + k->key + " would switch " + sw.feature +
                 " on in every variant; write [" + sw.table + "] into the base scene (with " +
                 (std::string(sw.table) == "turbulence" ? "model = \"none\"" : "enabled = false") +
                 " to keep it off), or vary " + sw.switch_key + " too");
    }
  }
}

void ReadGrid(const toml::table& g, StudySpec& s, const toml::table& base, const Reader& r) {
  for (const auto& [k, node] : g) {
    const std::string key(k.str());
    const std::string where = "grid." + key;
    if (const toml::table* t = node.as_table(); t && !t->empty()) {
      // [grid] safety.enabled = [...] without quotes is a table safety.
      r.Fail(LineOf(node), where, "a table, not a list of values: write a dotted scene key in quotes, \"" + key + "." +
                                      std::string(t->begin()->first.str()) + "\" = [...]");
    }
    GridAxis axis;
    axis.key = KeyOf(key, LineOf(node), base, r, where);
    const toml::array* a = node.as_array();
    if (!a || a->empty()) r.Fail(LineOf(node), where, std::string("expected a non-empty array of values, got ") + (a ? "an empty array" : TypeName(node)));
    if (a->size() > 1'000'000) r.Fail(LineOf(node), where, "more than 1000000 values");
    if (axis.key.per_uav && IsCategorical(axis.key.kind)) r.Fail(LineOf(node), where, "a per-UAV key holds numbers");
    for (const auto& e : *a) {
      std::vector<double> v;
      if (IsCategorical(axis.key.kind)) {
        ReadLabel(e, axis, where, base, r);
        continue;
      }
      if (axis.key.kind == KeyKind::kVector3) {
        v = r.Numbers(e, where);
        if (v.size() != 1 && v.size() != 3) r.Fail(LineOf(e), where, "each value of a 3-vector key is a number or [x, y, z]");
        if (v.size() == 1) v = {v[0], v[0], v[0]};
      } else {
        if (axis.key.kind == KeyKind::kInteger && !e.is_integer()) {
          r.Fail(LineOf(e), where, std::string("the key holds an integer, got ") + TypeName(e));
        }
        v = {r.Number(e, where)};
      }
      if (auto why = ValueProblem(base, axis.key, v)) {
        r.Fail(LineOf(e), where, "value " + Shown(v) + " makes the base scene invalid: " + *why);
      }
      axis.values.push_back(v);
    }
    s.grid.push_back(std::move(axis));
  }
}

void ReadRandom(const toml::table& t, StudySpec& s, const toml::table& base, const Scenario& base_scene, const Reader& r) {
  std::set<std::string> gridded;
  for (const GridAxis& g : s.grid) gridded.insert(g.key.key);
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    const std::string where = "random." + key;
    const int line = LineOf(node);
    if (gridded.count(key)) r.Fail(line, where, "the key is also in [grid]; vary it in one of them");
    RandomKey rk;
    rk.key = KeyOf(key, line, base, r, where);
    if (IsCategorical(rk.key.kind)) r.Fail(line, where, "a string or boolean key is varied on a [grid], by its values");
    const toml::table* d = node.as_table();
    if (!d || d->size() != 1) {
      r.Fail(line, where, "expected one distribution, e.g. { uniform = [lo, hi] } (uniform, log_uniform, normal, "
                          "jitter_normal_m, jitter_uniform_m)");
    }
    const auto first = d->begin();
    const toml::node& dv = first->second;
    const std::string dist(first->first.str());
    const std::string dwhere = where + "." + dist;
    rk.params = r.Numbers(dv, dwhere);
    auto need = [&](size_t n, const char* what) {
      if (rk.params.size() != n) r.Fail(LineOf(dv), dwhere, std::string("expected ") + what);
    };
    auto check_value = [&](double v, const char* what) {
      if (auto why = ValueProblem(base, rk.key, {v})) {
        r.Fail(LineOf(dv), dwhere, std::string(what) + " " + FormatNumber(v) + " makes the base scene invalid: " + *why);
      }
    };
    if (dist == "uniform" || dist == "log_uniform") {
      rk.dist = dist == "uniform" ? Distribution::kUniform : Distribution::kLogUniform;
      need(2, "[lo, hi]");
      if (!(rk.params[0] < rk.params[1])) r.Fail(LineOf(dv), dwhere, "needs lo < hi, got [" + FormatNumber(rk.params[0]) + ", " + FormatNumber(rk.params[1]) + "]");
      if (rk.dist == Distribution::kLogUniform && !(rk.params[0] > 0)) {
        r.Fail(LineOf(dv), dwhere, "needs 0 < lo, got " + FormatNumber(rk.params[0]));
      }
      check_value(rk.params[0], "lo");
      check_value(rk.params[1], "hi");
    } else if (dist == "normal") {
      rk.dist = Distribution::kNormal;
      need(2, "[mean, sd]");
      if (!(rk.params[1] > 0)) r.Fail(LineOf(dv), dwhere, "needs sd > 0, got " + FormatNumber(rk.params[1]));
      if (rk.params[1] > kMaxSpread) r.Fail(LineOf(dv), dwhere, "needs sd <= " + FormatNumber(kMaxSpread) + ", got " + FormatNumber(rk.params[1]));
      check_value(rk.params[0], "mean");
    } else if (dist == "jitter_normal_m" || dist == "jitter_uniform_m") {
      rk.dist = dist == "jitter_normal_m" ? Distribution::kJitterNormal : Distribution::kJitterUniform;
      if (rk.key.kind == KeyKind::kInteger) r.Fail(LineOf(dv), dwhere, "an integer key cannot be jittered; use uniform or normal");
      if (rk.params.size() == 3 && rk.key.kind != KeyKind::kVector3) {
        r.Fail(LineOf(dv), dwhere, "a scalar key takes one " + std::string(rk.dist == Distribution::kJitterNormal ? "sd" : "half-width"));
      }
      if (rk.params.size() != 1 && rk.params.size() != 3) r.Fail(LineOf(dv), dwhere, "expected a number or [x, y, z]");
      for (double p : rk.params) {
        if (!(p >= 0)) r.Fail(LineOf(dv), dwhere, "must not be negative, got " + FormatNumber(p));
        if (p > kMaxSpread) r.Fail(LineOf(dv), dwhere, "must be at most " + FormatNumber(kMaxSpread) + ", got " + FormatNumber(p));
      }
      // The base value the jitter is added to.
      const std::string sub = rk.key.per_uav ? rk.key.key.substr(4) : rk.key.key;
      const bool uav_default = rk.key.per_uav && (sub == "speed_mps" || sub == "heading_deg" || sub == "gamma_deg");
      if (!rk.key.per_uav && !detail::GetValue(base, sub)) {
        r.Fail(LineOf(dv), dwhere, "jitter is added to the base value, and the base scene does not set " + sub + "; set it there or use uniform or normal");
      }
      if (rk.key.per_uav && !uav_default && sub != "position_m") {
        toml::table copy = base;
        const toml::array* a = detail::UavArray(copy);
        bool all = a != nullptr;
        if (a) {
          for (const auto& u : *a) all = all && u.is_table() && detail::GetValue(*u.as_table(), sub);
        }
        if (!all) r.Fail(LineOf(dv), dwhere, "jitter is added to the base value, and not every [[uav]] of the base sets " + sub);
      }
    } else {
      r.Fail(LineOf(dv), where, "unknown distribution \"" + dist + "\" (uniform, log_uniform, normal, jitter_normal_m, jitter_uniform_m)");
    }
    (void)base_scene;
    s.random.push_back(std::move(rk));
  }
}

void ReadCloud(const toml::table& c, StudySpec& s, const Reader& r, int line) {
  CloudSpec cloud;
  cloud.line = line;
  bool has_n = false;
  for (const auto& [k, node] : c) {
    const std::string key(k.str());
    const std::string where = "cloud." + key;
    if (key == "n_uav") {
      has_n = true;
      if (const toml::array* a = node.as_array()) {
        if (a->size() != 2) r.Fail(LineOf(node), where, "expected an integer or [min, max]");
        cloud.n_uav_min = static_cast<int>(r.Integer(*a->get(0), where, 2, 200));
        cloud.n_uav_max = static_cast<int>(r.Integer(*a->get(1), where, 2, 200));
        if (cloud.n_uav_min > cloud.n_uav_max) r.Fail(LineOf(node), where, "needs min <= max");
      } else {
        cloud.n_uav_min = cloud.n_uav_max = static_cast<int>(r.Integer(node, where, 2, 200));
      }
    } else if (key == "box_m") {
      const std::vector<double> v = r.Numbers(node, where);
      if (v.size() != 3) r.Fail(LineOf(node), where, "expected [x, y, z]");
      for (int i = 0; i < 3; ++i) {
        if (!(v[i] >= 0 && v[i] <= 1e5)) r.Fail(LineOf(node), where, "each extent must be in [0, 100000] m, got " + FormatNumber(v[i]));
        cloud.box_m[i] = v[i];
      }
    } else if (key == "min_spacing_m") {
      cloud.min_spacing_m = r.Number(node, where);
      if (!(cloud.min_spacing_m >= 0 && cloud.min_spacing_m <= 1e4)) r.Fail(LineOf(node), where, "must be in [0, 10000] m");
    } else if (key == "slot_spacing_m") {
      cloud.slot_spacing_m = r.Number(node, where);
      if (!(cloud.slot_spacing_m > 0 && cloud.slot_spacing_m <= 1e4)) r.Fail(LineOf(node), where, "must be in (0, 10000] m");
    } else if (key == "max_cd_product") {
      cloud.max_cd_product = r.Number(node, where);
      if (!(cloud.max_cd_product > 0 && cloud.max_cd_product < 1)) r.Fail(LineOf(node), where, "must be in (0, 1): K = 1 - N c d must stay positive");
    } else {
      r.Fail(LineOf(node), where, "unknown key (n_uav, box_m, min_spacing_m, slot_spacing_m, max_cd_product)");
    }
  }
  if (!has_n) r.Fail(line, "cloud.n_uav", "missing required key");
  s.cloud = cloud;
}

}  // namespace

StudySpec ParseStudy(std::string_view text, const std::string& source, const fs::path& dir) {
  const Reader r(source);
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw StudyError(source + ":" + std::to_string(e.source().begin.line) + ": TOML syntax error: " + std::string(e.description()));
  }
  StudySpec s;
  s.source = source;
  s.name = fs::path(source).stem().string();
  int base_line = 1;
  static const std::set<std::string> kKeys = {"name", "description",  "base", "samples", "seed", "keep",
                                              "keep_by", "common_draws", "grid", "random", "cloud"};
  for (const auto& [k, node] : root) {
    const std::string key(k.str());
    if (!kKeys.count(key)) {
      r.Fail(LineOf(node), key,
             "unknown key (name, description, base, samples, seed, keep, keep_by, common_draws, [grid], [random], [cloud])");
    }
    if (key == "common_draws") {
      if (!node.is_boolean()) r.Fail(LineOf(node), key, std::string("expected true or false, got ") + TypeName(node));
      s.common_draws = *node.value<bool>();
    }
    if (key == "name") s.name = r.String(node, key);
    if (key == "description") s.description = r.String(node, key);
    if (key == "base") {
      s.base = r.String(node, key);
      base_line = LineOf(node);
    }
    if (key == "samples") s.samples = static_cast<long>(r.Integer(node, key, 1, 10'000'000));
    if (key == "seed") s.seed = static_cast<std::uint64_t>(r.Integer(node, key, 0, INT64_MAX));
    if (key == "keep") s.keep = static_cast<long>(r.Integer(node, key, 0, 10'000));
    if (key == "keep_by") s.keep_by = KeepBy(r, node);
    if ((key == "grid" || key == "random" || key == "cloud") && !node.is_table()) {
      r.Fail(LineOf(node), key, std::string("expected a table [") + key + "], got " + TypeName(node));
    }
  }
  if (auto why = NameProblem(s.name)) {
    const toml::node* n = root.get("name");
    r.Fail(n ? LineOf(*n) : 1, "name", *why + " (it names the output folder out/<name>/)");
  }
  if (s.base.empty()) r.Fail(1, "base", "missing required key (a built-in scene name such as \"paper_hexagon\", or a scene file path relative to the study)");
  ResolveBase(s, dir, base_line, r);
  Scenario base_scene;
  try {
    base_scene = ParseScene(s.base_text, s.base_source);
  } catch (const SceneError& e) {
    r.Fail(base_line, "base", std::string("the base scene is invalid: ") + e.what());
  }
  const toml::table base = toml::parse(s.base_text, s.base_source);
  if (const toml::table* g = root["grid"].as_table()) ReadGrid(*g, s, base, r);
  if (const toml::table* c = root["cloud"].as_table()) ReadCloud(*c, s, r, LineOf(*c));
  if (const toml::table* t = root["random"].as_table()) ReadRandom(*t, s, base, base_scene, r);
  CheckNoKeySwitchesAFeatureOn(s, base, r);
  // The count, without overflow.
  long double count = s.samples;
  for (const GridAxis& g : s.grid) count *= static_cast<long double>(g.values.size());
  if (count > kMaxVariants) {
    const toml::node* n = root.get("samples");
    r.Fail(n ? LineOf(*n) : 1, "samples",
           "the study has " + FormatNumber(static_cast<double>(count)) + " variants (samples x grid points); at most " + std::to_string(kMaxVariants));
  }
  if (s.random.empty() && !s.cloud && s.samples > 1) {
    const toml::node* n = root.get("samples");
    r.Fail(n ? LineOf(*n) : 1, "samples", "more than one sample per grid point needs a [random] key or a [cloud]; the draws would be identical");
  }
  return s;
}

StudySpec LoadStudyFile(const fs::path& path) {
  // A FIFO would block in open() and a device never end: ReadWholeFile
  // refuses them unread.
  return ParseStudy(io::ReadWholeFile(path, "study file"), path.string(), path.parent_path());
}

namespace {

const char* KindName(KeyKind k) {
  switch (k) {
    case KeyKind::kNumber: return "number";
    case KeyKind::kInteger: return "integer";
    case KeyKind::kVector3: return "vector3";
    case KeyKind::kString: return "string";
    case KeyKind::kBool: return "boolean";
  }
  return "?";
}

KeyKind KindFrom(const std::string& s) {
  if (s == "integer") return KeyKind::kInteger;
  if (s == "vector3") return KeyKind::kVector3;
  if (s == "string") return KeyKind::kString;
  if (s == "boolean") return KeyKind::kBool;
  return KeyKind::kNumber;
}

nlohmann::json KeyJson(const VariedKey& k) {
  return {{"key", k.key}, {"kind", KindName(k.kind)}, {"per_uav", k.per_uav}, {"line", k.line}};
}

VariedKey KeyFrom(const nlohmann::json& j) {
  return {j.at("key").get<std::string>(), KindFrom(j.at("kind").get<std::string>()), j.at("per_uav").get<bool>(),
          j.at("line").get<int>()};
}

}  // namespace

std::string ResolvedStudyJson(const StudySpec& s) {
  nlohmann::json j;
  j["format"] = "uavform study 1";
  j["name"] = s.name;
  j["description"] = s.description;
  j["source"] = s.source;
  j["base"] = s.base;
  j["base_source"] = s.base_source;
  j["base_text"] = s.base_text;
  j["samples"] = s.samples;
  j["seed"] = s.seed;
  j["keep"] = s.keep;
  j["keep_by"] = s.keep_by;
  j["grid_points"] = s.grid_points();
  j["variants"] = s.variant_count();
  j["grid"] = nlohmann::json::array();
  for (const GridAxis& g : s.grid) {
    nlohmann::json axis = {{"key", KeyJson(g.key)}, {"values", g.values}};
    if (!g.labels.empty()) axis["labels"] = g.labels;
    j["grid"].push_back(axis);
  }
  if (s.common_draws) j["common_draws"] = true;  // absent when false: earlier studies keep their hash
  j["random"] = nlohmann::json::array();
  for (const RandomKey& rk : s.random) {
    j["random"].push_back({{"key", KeyJson(rk.key)}, {"distribution", ToString(rk.dist)}, {"params", rk.params}});
  }
  if (s.cloud) {
    const CloudSpec& c = *s.cloud;
    j["cloud"] = {{"n_uav", {c.n_uav_min, c.n_uav_max}},
                  {"box_m", {c.box_m[0], c.box_m[1], c.box_m[2]}},
                  {"min_spacing_m", c.min_spacing_m},
                  {"slot_spacing_m", c.slot_spacing_m},
                  {"max_cd_product", c.max_cd_product},
                  {"line", c.line}};
  } else {
    j["cloud"] = nullptr;
  }
  return j.dump(2) + "\n";
}

StudySpec StudyFromResolvedJson(const std::string& text, const std::string& source) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (j.value("format", "") != "uavform study 1") throw StudyError(source + ": not a resolved uavform study");
    StudySpec s;
    s.name = j.at("name");
    s.description = j.at("description");
    s.source = j.at("source");
    s.base = j.at("base");
    s.base_source = j.at("base_source");
    s.base_text = j.at("base_text");
    s.samples = j.at("samples");
    s.seed = j.at("seed");
    s.keep = j.at("keep");
    if (j.contains("keep_by")) s.keep_by = j.at("keep_by").get<std::vector<std::string>>();
    for (const auto& g : j.at("grid")) {
      s.grid.push_back({KeyFrom(g.at("key")), g.at("values").get<std::vector<std::vector<double>>>(),
                        g.value("labels", std::vector<std::string>{})});
    }
    s.common_draws = j.value("common_draws", false);
    for (const auto& r : j.at("random")) {
      RandomKey rk;
      rk.key = KeyFrom(r.at("key"));
      const std::string d = r.at("distribution");
      for (Distribution x : {Distribution::kUniform, Distribution::kLogUniform, Distribution::kNormal, Distribution::kJitterNormal,
                             Distribution::kJitterUniform}) {
        if (d == ToString(x)) rk.dist = x;
      }
      rk.params = r.at("params").get<std::vector<double>>();
      s.random.push_back(rk);
    }
    if (!j.at("cloud").is_null()) {
      const auto& c = j.at("cloud");
      CloudSpec cs;
      cs.n_uav_min = c.at("n_uav")[0];
      cs.n_uav_max = c.at("n_uav")[1];
      for (int i = 0; i < 3; ++i) cs.box_m[i] = c.at("box_m")[i];
      cs.min_spacing_m = c.at("min_spacing_m");
      cs.slot_spacing_m = c.at("slot_spacing_m");
      cs.max_cd_product = c.at("max_cd_product");
      cs.line = c.at("line");
      s.cloud = cs;
    }
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw StudyError(source + ": not a resolved uavform study: " + e.what());
  }
}

std::string StudyHash(const StudySpec& s) {
  // What makes the variants: not where the files were, the file's line
  // numbers, or how many run folders to keep.
  nlohmann::json j = nlohmann::json::parse(ResolvedStudyJson(s));
  for (const char* k : {"source", "base", "base_source", "keep", "keep_by"}) j.erase(k);
  for (auto& g : j["grid"]) g["key"].erase("line");
  for (auto& r : j["random"]) r["key"].erase("line");
  if (!j["cloud"].is_null()) j["cloud"].erase("line");
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(Fnv1a64(j.dump())));
  return buf;
}

}  // namespace uavform::study
