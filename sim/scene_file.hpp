#pragma once
/// @file scene_file.hpp
/// Reads a Scenario from a TOML scene file (schema: docs/scene-format.md).
/// Every key is checked: unknown keys, wrong types, missing required keys,
/// non-finite numbers and out-of-range values are errors that name the file,
/// the line and the key. Nothing is written while reading.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "io/bad_input.hpp"

#include "sim/scenario.hpp"

namespace uavform {

/// A scene-file mistake. what() is one line: "FILE:LINE: KEY: reason"
/// (line 0 when the error has no line: an unreadable file).
class SceneError : public BadInput {
 public:
  SceneError(std::string file, int line, std::string key, const std::string& reason)
      : BadInput(std::move(file), line, std::move(key), reason) {}
};

/// Parses and validates a scene file. Throws SceneError, or BadInput when the
/// file cannot be read ("FILE: cannot read scene file: REASON").
Scenario LoadSceneFile(const std::filesystem::path& path);

/// Parses and validates scene text; source_name is used in error messages and
/// as the default scene name.
Scenario ParseScene(std::string_view toml_text, const std::string& source_name);

/// The built-in default scene: the paper's scenario (scenes/paper_hexagon.toml,
/// compiled in).
std::string_view BuiltinPaperScene();

}  // namespace uavform
