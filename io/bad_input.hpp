#pragma once
/// @file bad_input.hpp
/// uavform's error policy, in one type. A mistake in what a user gave (the
/// command line, a scene, study or run folder, an image, a baseline, a
/// mesh) is a BadInput, or a type derived from it (SceneError, StudyError,
/// RunFolderError, ImageReadError, ManifestError), and the CLI exits 2 with
/// its what() on one line. Anything else is a run-time failure (a
/// std::runtime_error: a file that cannot be written, a library that fails;
/// exit 1) or a broken assumption of the code itself (std::logic_error and
/// std::invalid_argument: exit 1, reported as an internal error).

#include <stdexcept>
#include <string>

namespace uavform {

/// Bad input. what() is one line: the message as given, or
/// "FILE:LINE: KEY: reason" when it is made from its parts (":LINE" left out
/// for line 0, "KEY: " for an empty key).
class BadInput : public std::runtime_error {
 public:
  explicit BadInput(const std::string& message) : std::runtime_error(message) {}
  BadInput(std::string file, int line, std::string key, const std::string& reason);
  const std::string& file() const { return file_; }  ///< empty when the input is not a file
  int line() const { return line_; }                  ///< 1-based; 0 when there is no line
  const std::string& key() const { return key_; }     ///< the key or column; empty when none

 private:
  std::string file_;
  int line_ = 0;
  std::string key_;
};

/// A number as messages (and manifests) show it: the shortest text that
/// reads back as the same double, with a plain exponent (1e6, 1e-5, 2.5e-300),
/// and "nan", "inf", "-inf".
std::string FormatNumber(double v);

}  // namespace uavform
