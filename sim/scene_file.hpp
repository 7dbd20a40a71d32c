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

#include "sim/scenario.hpp"

namespace uavform {

/// A scene-file mistake. what() is one line: "FILE:LINE: KEY: reason".
class SceneError : public std::runtime_error {
 public:
  SceneError(std::string file, int line, std::string key, const std::string& reason);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  ///< 0 when the error has no line (unreadable file)
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

/// Parses and validates a scene file. Throws SceneError.
Scenario LoadSceneFile(const std::filesystem::path& path);

/// Parses and validates scene text; source_name is used in error messages and
/// as the default scene name.
Scenario ParseScene(std::string_view toml_text, const std::string& source_name);

/// The built-in default scene: the paper's scenario (scenes/paper_hexagon.toml,
/// compiled in).
std::string_view BuiltinPaperScene();

}  // namespace uavform
