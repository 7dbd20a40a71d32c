#include "io/bad_input.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <utility>

namespace uavform {

BadInput::BadInput(std::string file, int line, std::string key, const std::string& reason)
    : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                         (key.empty() ? std::string() : key + ": ") + reason),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)) {}

std::string FormatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  const size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string exp = s.substr(e + 1);
  const bool negative = exp[0] == '-';
  if (exp[0] == '+' || exp[0] == '-') exp.erase(0, 1);
  exp.erase(0, std::min(exp.find_first_not_of('0'), exp.size() - 1));
  return s.substr(0, e + 1) + (negative ? "-" : "") + exp;
}

}  // namespace uavform
