#include "study/results_table.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <tuple>

#include "io/atomic_write.hpp"
#include "run/line_reader.hpp"
#include "run/number_text.hpp"

namespace uavform::study {

namespace fs = std::filesystem;
using run::FormatDouble;
using run::FormatInt;
using run::kMaxDoubleChars;
using run::LineReader;
using run::ParseDouble;
using run::ParseInt;
using run::SplitFields;

namespace {

// A text field: quoted (RFC 4180) when it holds a comma or a quote; a line
// break becomes a space, so that every row is one line (the readers read
// lines).
void AppendText(std::string& out, std::string_view s) {
  const bool quoted = s.find_first_of(",\"") != std::string_view::npos;
  if (quoted) out += '"';
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' || c == '\r' ? ' ' : c;
  }
  if (quoted) out += '"';
}

void AppendDouble(std::string& out, double v) {
  char b[kMaxDoubleChars];
  out.append(b, FormatDouble(b, v));
}

void AppendOptional(std::string& out, const std::optional<double>& v) {
  if (v) AppendDouble(out, *v);
}

void AppendOptional(std::string& out, const std::optional<long long>& v) {
  if (v) out += std::to_string(*v);
}

// Splits a line into fields, honouring RFC 4180 quotes. Returns false for an
// unterminated quote.
bool SplitQuoted(std::string_view line, std::vector<std::string>& fields) {
  fields.clear();
  std::string cur;
  size_t i = 0;
  for (;;) {
    cur.clear();
    if (i < line.size() && line[i] == '"') {
      ++i;
      for (;;) {
        if (i >= line.size()) return false;
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            cur += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        cur += line[i++];
      }
      fields.push_back(cur);
      if (i == line.size()) return true;
      if (line[i] != ',') return false;
      ++i;
    } else {
      const size_t c = line.find(',', i);
      fields.emplace_back(line.substr(i, c == std::string_view::npos ? std::string_view::npos : c - i));
      if (c == std::string_view::npos) return true;
      i = c + 1;
    }
  }
}

[[noreturn]] void Fail(const fs::path& f, size_t line, std::string_view col, const std::string& why) {
  throw ResultsError(f.string() + ":" + std::to_string(line) + ": " + std::string(col) + ": " + why);
}

}  // namespace

std::string ResultsHeader(const std::vector<std::string>& varied) {
  std::string h = "index";
  for (const auto& v : varied) {
    h += ',';
    AppendText(h, v);
  }
  for (auto c : kResultColumns) {
    h += ',';
    h += c;
  }
  return h + "\n";
}

void AppendResultRow(std::string& out, const VariantRow& r) {
  out += std::to_string(r.index);
  for (double v : r.varied) {
    out += ',';
    AppendDouble(out, v);
  }
  out += ',';
  AppendText(out, r.status);
  // An invalid variant has no outcomes, not even "did not converge".
  out += r.status == "invalid" ? ",," : (r.converged ? ",1," : ",0,");
  AppendOptional(out, r.t_converged_s);
  for (const auto* v : {&r.w_final_max_m2, &r.min_separation_m, &r.min_separation_t_s, &r.input_saturation_fraction,
                        &r.assignment_cost_m, &r.optimal_assignment_cost_m}) {
    out += ',';
    AppendOptional(out, *v);
  }
  const auto text = [&out](const std::string& s) {
    out += ',';
    AppendText(out, s);
  };
  const auto optional = [&out](const auto& v) {
    out += ',';
    AppendOptional(out, v);
  };
  text(r.leader);
  optional(r.pi_iterations_mean);
  optional(r.pi_iterations_max);
  optional(r.pi_unconverged_calls);
  text(r.message);
  text(r.min_separation_uav_a);
  text(r.min_separation_uav_b);
  optional(r.start_separation_m);
  optional(r.safety_active_fraction);
  optional(r.safety_infeasible_samples);
  out += '\n';
}

std::vector<std::string> ParseResultsHeader(std::string_view line, const fs::path& csv) {
  std::vector<std::string> f;
  if (!SplitQuoted(line, f) || f.empty() || f[0] != "index") Fail(csv, 1, "header", "expected a results header starting with index");
  const size_t fixed = kResultColumns.size();
  if (f.size() < 1 + fixed) Fail(csv, 1, "header", "expected the columns index, the varied keys, then status ... safety_infeasible_samples");
  std::vector<std::string> varied(f.begin() + 1, f.end() - static_cast<long>(fixed));
  for (size_t c = 0; c < fixed; ++c) {
    if (f[1 + varied.size() + c] != kResultColumns[c]) {
      Fail(csv, 1, f[1 + varied.size() + c], "expected column " + std::string(kResultColumns[c]) + " here");
    }
  }
  return varied;
}

void ParseResultRow(std::string_view line, const std::vector<std::string>& varied_columns, LineReader& in,
                    std::vector<std::string>& f, VariantRow& r) {
  const fs::path& csv = in.path();
  // The line number only for an error (after a Seek it is counted from the file).
  const auto ln = [&in] { return in.line_number(); };
  const size_t ncols = 1 + varied_columns.size() + kResultColumns.size();
  {
    if (!SplitQuoted(line, f)) Fail(csv, ln(), "row", "unterminated quote");
    if (f.size() != ncols) Fail(csv, ln(), "row", "expected " + std::to_string(ncols) + " fields, got " + std::to_string(f.size()));
    r = VariantRow{};
    const auto idx = ParseInt(f[0]);
    if (!idx || *idx < 0) Fail(csv, ln(), "index", "\"" + f[0] + "\" is not an index");
    r.index = static_cast<long>(*idx);
    size_t c = 1;
    auto number = [&](std::string_view name) -> std::optional<double> {
      const std::string& s = f[c++];
      if (s.empty()) return std::nullopt;
      const auto v = ParseDouble(s);
      if (!v || !std::isfinite(*v)) Fail(csv, ln(), name, "\"" + s + "\" is not a finite number");
      return v;
    };
    for (const auto& name : varied_columns) {
      const auto v = number(name);
      if (!v) Fail(csv, ln(), name, "a varied value cannot be empty");
      r.varied.push_back(*v);
    }
    r.status = f[c++];
    if (r.status != "completed" && r.status != "envelope_exit" && r.status != "integrator_failure" && r.status != "invalid") {
      Fail(csv, ln(), "status", "\"" + r.status + "\" is not completed, envelope_exit, integrator_failure or invalid");
    }
    const std::string conv = f[c++];
    if (r.status == "invalid" ? !conv.empty() : (conv != "0" && conv != "1")) {
      Fail(csv, ln(), "converged", r.status == "invalid" ? "must be empty for an invalid variant, got \"" + conv + "\""
                                                         : "expected 0 or 1, got \"" + conv + "\"");
    }
    r.converged = conv == "1";
    r.t_converged_s = number("t_converged_s");
    r.w_final_max_m2 = number("w_final_max_m2");
    r.min_separation_m = number("min_separation_m");
    r.min_separation_t_s = number("min_separation_t_s");
    r.input_saturation_fraction = number("input_saturation_fraction");
    r.assignment_cost_m = number("assignment_cost_m");
    r.optimal_assignment_cost_m = number("optimal_assignment_cost_m");
    r.leader = f[c++];
    r.pi_iterations_mean = number("pi_iterations_mean");
    for (auto* slot : {&r.pi_iterations_max, &r.pi_unconverged_calls}) {
      const std::string& s = f[c++];
      if (s.empty()) continue;
      const auto v = ParseInt(s);
      if (!v || *v < 0) Fail(csv, ln(), slot == &r.pi_iterations_max ? "pi_iterations_max" : "pi_unconverged_calls", "\"" + s + "\" is not a count");
      *slot = *v;
    }
    r.message = f[c++];
    r.min_separation_uav_a = f[c++];
    r.min_separation_uav_b = f[c++];
    r.start_separation_m = number("start_separation_m");
    r.safety_active_fraction = number("safety_active_fraction");
    if (const std::string& s = f[c++]; !s.empty()) {
      const auto v = ParseInt(s);
      if (!v || *v < 0) Fail(csv, ln(), "safety_infeasible_samples", "\"" + s + "\" is not a count");
      r.safety_infeasible_samples = *v;
    }
    if (r.converged != r.t_converged_s.has_value()) Fail(csv, ln(), "t_converged_s", "must be given exactly when converged is 1");
  }
}

std::vector<std::string> ForEachResult(const fs::path& csv, bool allow_torn_tail,
                                       const std::function<void(VariantRow&)>& each_row) {
  LineReader in(csv);
  std::string_view line;
  if (!in.Next(line)) Fail(csv, 1, "header", "the file is empty");
  const std::vector<std::string> varied = ParseResultsHeader(line, csv);
  std::vector<std::string> fields;
  VariantRow row;
  while (in.Next(line)) {
    if (in.last_line_unterminated() && allow_torn_tail) break;
    if (line.empty()) continue;
    ParseResultRow(line, varied, in, fields, row);
    each_row(row);
  }
  return varied;
}

ResultsTable ReadResults(const fs::path& csv, bool allow_torn_tail) {
  ResultsTable t;
  // The rows counted first: a growing vector would hold up to twice them.
  if (const size_t lines = run::CountLines(csv); lines > 1) t.rows.reserve(lines - 1);
  t.varied_columns = ForEachResult(csv, allow_torn_tail, [&t](VariantRow& r) { t.rows.push_back(std::move(r)); });
  return t;
}

void WriteResults(io::StreamingFile& f, const ResultsTable& t) {
  f.Append(ResultsHeader(t.varied_columns));
  std::string row;
  for (const VariantRow& r : t.rows) {
    row.clear();
    AppendResultRow(row, r);
    f.Append(row);
  }
}

void WriteResults(const fs::path& csv, const ResultsTable& t) {
  io::StreamingFile f(csv, "WriteResults()");
  WriteResults(f, t);
  f.Commit();
}

}  // namespace uavform::study
