#pragma once
// Internal to study/: reading and changing scene keys in a parsed TOML
// table by dotted path, and asking the scene parser what a key holds.

#include <toml++/toml.h>

#include <optional>
#include <string>
#include <vector>

#include "study/study_spec.hpp"

namespace uavform::study::detail {

/// The UAV tables of a scene ([[uav]]), or none.
toml::array* UavArray(toml::table& root);

/// Sets key (dotted, without the "uav." prefix for per-UAV keys: pass the
/// UAV's table as root) to value: a number, an integer (rounded) or an array
/// of 3 numbers.
void SetValue(toml::table& root, const std::string& dotted, KeyKind kind, const std::vector<double>& value);

/// The value at key, if it is a number or an array of 3 numbers.
std::optional<std::vector<double>> GetValue(const toml::table& root, const std::string& dotted);
/// Sets a string key to label, or a boolean key to label == "true".
void SetLabel(toml::table& root, const std::string& dotted, KeyKind kind, const std::string& label);

/// The scene text of a table.
std::string Format(const toml::table& root);

/// What the scene parser says about setting key to a number: its kind, or
/// why it cannot be varied ("unknown key", "not a number"). Throws nothing.
struct Probe {
  bool ok = false;
  KeyKind kind = KeyKind::kNumber;
  std::string why;
};
Probe ProbeKey(const toml::table& base, const std::string& key);

/// Why a scene text is not a valid scene: the key the parser named and its
/// reason ("must be in [0.001, 300], got -1").
struct SceneProblemInfo {
  std::string key, reason;
  std::string Text() const { return key.empty() ? reason : key + ": " + reason; }
};
std::optional<SceneProblemInfo> SceneProblem(const std::string& toml_text);

}  // namespace uavform::study::detail
