#pragma once
/// @file progress.hpp
/// A one-line progress bar on stderr, drawn only when stderr is a terminal.

#include <chrono>
#include <string>

namespace uavform::app {

class ProgressBar {
 public:
  /// label: what is being done; total: the value at 100 %.
  ProgressBar(std::string label, double total);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Redraws at most 20 times a second.
  void Update(double value);
  /// The same, with a note after the percentage ("417/1000 variants, ...").
  void Update(double value, const std::string& note);
  /// Clears the line.
  void Finish();

 private:
  std::string label_;
  double total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace uavform::app
