#include "study/scene_edit.hpp"

#include <cmath>
#include <sstream>

#include "sim/scene_file.hpp"

namespace uavform::study::detail {

namespace {

// The table holding the last component of dotted (created as needed), and
// that component.
std::pair<toml::table*, std::string> Parent(toml::table& root, const std::string& dotted) {
  toml::table* t = &root;
  size_t start = 0;
  for (;;) {
    const size_t dot = dotted.find('.', start);
    if (dot == std::string::npos) return {t, dotted.substr(start)};
    const std::string part = dotted.substr(start, dot - start);
    toml::node* n = t->get(part);
    if (!n) {
      t->insert(part, toml::table{});
      n = t->get(part);
    }
    if (!n->is_table()) return {nullptr, ""};
    t = n->as_table();
    start = dot + 1;
  }
}

}  // namespace

toml::array* UavArray(toml::table& root) {
  toml::node* n = root.get("uav");
  return n ? n->as_array() : nullptr;
}

void SetValue(toml::table& root, const std::string& dotted, KeyKind kind, const std::vector<double>& value) {
  auto [t, key] = Parent(root, dotted);
  if (!t) return;  // a non-table in the path: the scene parser will say so
  if (kind == KeyKind::kVector3) {
    toml::array a;
    for (size_t i = 0; i < 3; ++i) a.push_back(value[value.size() == 3 ? i : 0]);
    t->insert_or_assign(key, std::move(a));
  } else if (kind == KeyKind::kInteger) {
    t->insert_or_assign(key, static_cast<int64_t>(std::llround(value[0])));
  } else {
    t->insert_or_assign(key, value[0]);
  }
}

void SetLabel(toml::table& root, const std::string& dotted, KeyKind kind, const std::string& label) {
  auto [t, key] = Parent(root, dotted);
  if (!t) return;
  if (kind == KeyKind::kBool) {
    t->insert_or_assign(key, label == "true");
  } else {
    t->insert_or_assign(key, label);
  }
}

std::optional<std::vector<double>> GetValue(const toml::table& root, const std::string& dotted) {
  const toml::node* n = root.at_path(dotted).node();
  if (!n) return std::nullopt;
  if (n->is_number()) return std::vector<double>{*n->value<double>()};
  if (const toml::array* a = n->as_array(); a && a->size() == 3) {
    std::vector<double> v;
    for (const auto& e : *a) {
      if (!e.is_number()) return std::nullopt;
      v.push_back(*e.value<double>());
    }
    return v;
  }
  return std::nullopt;
}

std::string Format(const toml::table& root) {
  std::ostringstream o;
  o << root << "\n";
  return o.str();
}

std::optional<SceneProblemInfo> SceneProblem(const std::string& toml_text) {
  try {
    ParseScene(toml_text, "variant.toml");
    return std::nullopt;
  } catch (const SceneError& e) {
    // "variant.toml:LINE: KEY: reason"
    const std::string m = e.what();
    const size_t at = e.key().empty() ? std::string::npos : m.find(e.key() + ": ");
    if (at != std::string::npos) return SceneProblemInfo{e.key(), m.substr(at + e.key().size() + 2)};
    const size_t c = m.find(": ");
    return SceneProblemInfo{e.key(), c == std::string::npos ? m : m.substr(c + 2)};
  } catch (const std::exception& e) {
    return SceneProblemInfo{"", e.what()};
  }
}

Probe ProbeKey(const toml::table& base, const std::string& key) {
  Probe p;
  const bool per_uav = key.rfind("uav.", 0) == 0;
  const std::string sub = per_uav ? key.substr(4) : key;
  if (sub.empty() || (per_uav && sub.find('.') != std::string::npos)) {
    p.why = "not a scene key";
    return p;
  }
  toml::table t = base;
  if (per_uav) {
    toml::array* a = UavArray(t);
    if (!a || a->empty() || !a->get(0)->is_table()) {
      p.why = "the base scene has no [[uav]] tables";
      return p;
    }
    SetValue(*a->get(0)->as_table(), sub, KeyKind::kNumber, {1.0});
  } else {
    SetValue(t, sub, KeyKind::kNumber, {1.0});
  }
  const std::string expect_key = per_uav ? "uav[0]." + sub : sub;
  try {
    ParseScene(Format(t), "probe.toml");
  } catch (const SceneError& e) {
    const std::string k = e.key();
    std::string m = e.what();
    const size_t at = m.find(k + ": ");
    const std::string reason = at == std::string::npos ? m : m.substr(at + k.size() + 2);
    const bool about_key = k == expect_key || k.rfind(expect_key + "[", 0) == 0 ||
                           (expect_key.rfind(k + ".", 0) == 0 && !k.empty());
    if (about_key) {
      if (reason.rfind("unknown key", 0) == 0) {
        p.why = "not a scene key";
        return p;
      }
      if (reason.rfind("expected an array of 3", 0) == 0) {
        p.ok = true;
        p.kind = KeyKind::kVector3;
        return p;
      }
      if (reason.rfind("expected an integer", 0) == 0) {
        p.ok = true;
        p.kind = KeyKind::kInteger;
        return p;
      }
      if (reason.rfind("expected a string", 0) == 0) {
        p.ok = true;
        p.kind = KeyKind::kString;
        return p;
      }
      if (reason.rfind("expected true or false", 0) == 0) {
        p.ok = true;
        p.kind = KeyKind::kBool;
        return p;
      }
      if (reason.rfind("expected a table", 0) == 0) {
        p.why = "a table of the scene, not a number";
        return p;
      }
      if (reason.rfind("expected", 0) == 0) {
        p.why = "not a numeric scene key (the scene parser says: " + reason + ")";
        return p;
      }
    }
  } catch (const std::exception&) {
  }
  p.ok = true;  // a number is accepted (perhaps out of range, which is the value's fault)
  return p;
}

}  // namespace uavform::study::detail
