#pragma once
/// @file number_text.hpp
/// Numbers as run-folder text. Doubles are written as the shortest text
/// that reads back as the same double (std::to_chars without a precision:
/// round-trip exact, the same text on every run and machine), and read with
/// std::from_chars (no locale, no allocation).

#include <charconv>
#include <cstddef>
#include <optional>
#include <string_view>

namespace uavform::run {

/// Longest text FormatDouble writes ("-2.2250738585072014e-308" is 24).
inline constexpr size_t kMaxDoubleChars = 32;

/// Writes v at p (room for kMaxDoubleChars); returns one past the end.
inline char* FormatDouble(char* p, double v) { return std::to_chars(p, p + kMaxDoubleChars, v).ptr; }

/// Writes v at p (room for 21 characters); returns one past the end.
inline char* FormatInt(char* p, long long v) { return std::to_chars(p, p + 21, v).ptr; }

/// The whole of s as a double, or nothing (also for "", "1x", " 1").
inline std::optional<double> ParseDouble(std::string_view s) {
  double v = 0;
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, v);
  if (r.ec != std::errc() || r.ptr != end || s.empty()) return std::nullopt;
  return v;
}

/// The whole of s as a 64-bit integer, or nothing.
inline std::optional<long long> ParseInt(std::string_view s) {
  long long v = 0;
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, v);
  if (r.ec != std::errc() || r.ptr != end || s.empty()) return std::nullopt;
  return v;
}

}  // namespace uavform::run
