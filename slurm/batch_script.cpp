#include "slurm/batch_script.hpp"
#include "io/bad_input.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "io/subprocess.hpp"

namespace uavform::slurm {
namespace {

namespace fs = std::filesystem;

bool HasControl(std::string_view s) {
  for (unsigned char c : s) {
    if (c < 0x20 || c == 0x7f) return true;
  }
  return false;
}

// A log name on an #SBATCH line: double-quoted with '"' escaped, and '%'
// doubled in the path (sbatch reads %j, %A, %a, ... as replacement
// symbols), then the pattern, which sbatch fills in.
std::string SbatchLogName(std::string_view path, std::string_view pattern) {
  std::string q = "\"";
  for (char c : path) {
    if (c == '"') q += '\\';
    if (c == '%') q += '%';
    q += c;
  }
  return q + std::string(pattern) + "\"";
}

std::string JobName(std::string_view name) {
  std::string n;
  for (char c : name) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
                       c == '-';
    n += plain ? c : '_';
  }
  return n.empty() ? "uavform" : n;
}

}  // namespace

std::string ShellQuote(std::string_view s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

void CheckSbatchArg(const std::string& arg) {
  if (HasControl(arg)) {
    throw BadInput("--sbatch-arg: \"" + io::OneLine(arg, std::string::npos) +
                                "\" holds a newline or another control character; give one sbatch option per --sbatch-arg");
  }
  if (arg.empty() || arg[0] != '-') {
    throw BadInput("--sbatch-arg: expected an sbatch option such as --time=02:00:00 or --partition=long, got \"" +
                                arg + "\"");
  }
}

std::string BatchScriptText(const BatchScript& s) {
  const std::string log_dir = s.log_dir.string();
  if (HasControl(log_dir) || log_dir.find('\\') != std::string::npos) {
    throw BadInput(log_dir + ": a folder with a backslash or a control character in its name cannot hold Slurm's "
                                "logs (sbatch reads them in #SBATCH lines); use another --out");
  }
  for (const std::string& a : s.sbatch_args) CheckSbatchArg(a);
  const std::string ids = s.array_tasks > 0 ? "%A_%a" : "%j";
  std::string t = "#!/bin/bash\n";
  t += "#SBATCH --job-name=" + JobName(s.job_name) + "\n";
  if (s.array_tasks > 0) t += "#SBATCH --array=0-" + std::to_string(s.array_tasks - 1) + "\n";
  // sbatch writes these names after replacing %A, %a, %j; a requeued task appends.
  const std::string stem = (s.log_dir / s.log_stem).string();
  t += "#SBATCH --output=" + SbatchLogName(stem, "-" + ids + ".out") + "\n";
  t += "#SBATCH --error=" + SbatchLogName(stem, "-" + ids + ".err") + "\n";
  t += "#SBATCH --open-mode=append\n";
  for (const std::string& a : s.sbatch_args) t += "#SBATCH " + a + "\n";
  t += "#\n";
  for (const std::string& c : s.comment) t += (c.empty() ? "#" : "# " + c) + "\n";
  t += "set -euo pipefail\n";
  t += "exec " + s.command + "\n";
  return t;
}

fs::path FindSbatch() {
  const char* path = std::getenv("PATH");
  const std::string p = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= p.size()) {
    const size_t end = p.find(':', start);
    const std::string dir = p.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!dir.empty()) {
      const fs::path cand = fs::path(dir) / "sbatch";
      if (access(cand.c_str(), X_OK) == 0) return cand;
    }
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

std::string Submit(const fs::path& sbatch, const fs::path& script, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {sbatch.string(), "--parsable"};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back(script.string());
  const io::ChildResult child = io::RunProgram(argv, "sbatch");
  const int status = child.exit_code();
  const std::string& output = child.output;
  // --parsable prints "JOBID" or "JOBID;CLUSTER" on a line of its own (warnings may come before it).
  std::string id;
  std::istringstream in(output);
  std::string line;
  while (std::getline(in, line)) {
    const std::string first = line.substr(0, line.find(';'));
    if (!first.empty() && first.find_first_not_of("0123456789") == std::string::npos) id = first;
  }
  if (status != 0 || id.empty()) {
    throw std::runtime_error("sbatch " + script.string() + " failed: " +
                             (output.empty() ? "exit status " + std::to_string(status) : io::OneLine(output, std::string::npos)));
  }
  return id;
}

fs::path SelfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the uavform binary: /proc/self/exe: " + ec.message());
  return p;
}

}  // namespace uavform::slurm
