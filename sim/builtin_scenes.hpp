#pragma once
/// @file builtin_scenes.hpp
/// The shipped scenes (scenes/*.toml), compiled into the program so that a
/// study or a command can name them ("paper_hexagon", "vee_nine", ...)
/// without knowing where the source tree is.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace uavform {

/// The text of the shipped scene `name` (file stem), if there is one.
std::optional<std::string_view> BuiltinScene(std::string_view name);

/// The names of all shipped scenes, sorted.
std::vector<std::string> BuiltinSceneNames();

}  // namespace uavform
