#pragma once
// Runs the uavform executable as a user would, from a shell.

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../test_files.hpp"

namespace uavform::test {

struct CliResult {
  int status;  ///< exit status, or -1 if killed by a signal
  std::string out, err;
};

/// The binary under test: the one built with the tests, or $UAVFORM_TEST_EXE
/// (to run the CLI tests against another build, e.g. to see which of them
/// an older version fails).
inline std::string Exe() {
  const char* e = std::getenv("UAVFORM_TEST_EXE");
  return e && *e ? e : UAVFORM_EXE;
}

/// Runs `uavform ARGS` through /bin/sh (ARGS is shell text: quote as needed),
/// in the folder cwd if one is given, with the environment assignments
/// `env` ("PATH=/x") before it.
inline CliResult Exec(const std::string& args, const std::filesystem::path& cwd = {}, const std::string& env = {}) {
  // CTest runs tests in parallel processes: give each call its own files.
  static int calls = 0;
  const TempDir dir("cli_exec_" + std::to_string(calls++));
  const std::filesystem::path out = dir / "out.txt", err = dir / "err.txt";
  const std::string cd = cwd.empty() ? std::string() : "cd '" + cwd.string() + "' && ";
  const std::string cmd = cd + env + (env.empty() ? "" : " ") + Exe() + " " + args + " > " + out.string() + " 2> " + err.string();
  const int raw = std::system(cmd.c_str());
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  return CliResult{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
}

/// s quoted for /bin/sh: inside single quotes, each ' as '\''.
inline std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Runs a batch script as Slurm runs it: with bash, from / (so relative
/// paths would fail), with the environment assignments env (shell text),
/// appending its output to log; returns bash's exit status.
inline int RunScript(const std::filesystem::path& script, const std::string& env, const std::filesystem::path& log) {
  const std::string cmd = "cd / && env " + env + " bash " + Quote(script.string()) + " >> " + Quote(log.string()) + " 2>&1";
  const int raw = std::system(cmd.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

/// Base scene B: three UAVs, two slots, 20 s.
inline std::string SceneB(const std::string& extra_simulation = "", const std::string& extra_flight = "") {
  return "name = \"rot_0\"\n[simulation]\nt_end_s = 20.0\n" + extra_simulation +
         "[flight]\ncruise_velocity_mps = [30.45, 0.0, 0.0]\nrelative_origin_m = [0.0, 0.0, 0.0]\n" + extra_flight +
         "[formation]\nslots_m = [[-20.0, 20.0, 0.0], [-20.0, -20.0, 0.0]]\n"
         "[[uav]]\nid = \"a\"\nposition_m = [0.0, 0.0, 500.0]\n"
         "[[uav]]\nid = \"b\"\nposition_m = [-10.0, 5.0, 500.0]\n"
         "[[uav]]\nid = \"c\"\nposition_m = [-15.0, -25.0, 505.0]\n";
}

}  // namespace uavform::test

#include <spawn.h>
#include <sys/resource.h>

#include <vector>

extern char** environ;

namespace uavform::test {

/// Replaces the first `from` in s by `to` (scene variants in tests).
inline std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t p = s.find(from);
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

/// Runs uavform with args (no shell), output to /dev/null; returns the exit
/// status and the child's peak resident memory in bytes.
inline std::pair<int, long> ExecMeasuringMemory(const std::vector<std::string>& args) {
  std::vector<std::string> all = {Exe()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) return {-1, 0};
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  struct rusage ru {};
  wait4(pid, &status, 0, &ru);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ru.ru_maxrss * 1024L};
}

}  // namespace uavform::test
