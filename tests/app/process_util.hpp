#pragma once
// The uavform executable as a child process the test can watch and signal,
// and small tmpfs file systems to fill up.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_util.hpp"
#include "io/atomic_write.hpp"

extern char** environ;

namespace uavform::test {

/// `uavform ARGS...` running in the background, stdout and stderr to files.
class Child {
 public:
  /// env: extra NAME=VALUE entries (they win over the inherited ones).
  explicit Child(const std::vector<std::string>& args, const std::vector<std::string>& env = {})
      : files_(NextFolderName()), out_(files_ / "stdout"), err_(files_ / "stderr") {
    std::vector<std::string> all = {Exe()};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> envs = env;
    for (char** e = environ; *e; ++e) {
      const std::string kv = *e;
      bool overridden = false;
      for (const std::string& x : env) overridden |= kv.substr(0, kv.find('=') + 1) == x.substr(0, x.find('=') + 1);
      if (!overridden) envs.push_back(kv);
    }
    std::vector<char*> envp;
    for (auto& e : envs) envp.push_back(e.data());
    envp.push_back(nullptr);
    // SIGINT and SIGTERM as a terminal's foreground process has them (a
    // shell running the tests in the background would have SIGINT ignored).
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t defaults;
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGINT);
    sigaddset(&defaults, SIGTERM);
    posix_spawnattr_setsigdefault(&attr, &defaults);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, argv[0], &fa, &attr, argv.data(), envp.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
  }
  ~Child() {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, SIGKILL);
      Wait();
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  /// True while the child has not exited.
  bool Running() {
    if (status_) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) status_ = st;
    return !status_;
  }
  void Signal(int sig) { ::kill(pid_, sig); }
  /// waitpid status.
  int Wait() {
    if (!status_) {
      int st = 0;
      while (::waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
      }
      status_ = st;
    }
    return *status_;
  }
  /// The exit code, or -signal if a signal ended it.
  int ExitCode() {
    const int st = Wait();
    return WIFEXITED(st) ? WEXITSTATUS(st) : -WTERMSIG(st);
  }
  std::string Stdout() const { return Slurp(out_); }
  std::string Stderr() const { return Slurp(err_); }

 private:
  // A folder of each child's own for its stdout and stderr files.
  static std::string NextFolderName() {
    static int n = 0;
    return "child_" + std::to_string(n++);
  }

  pid_t pid_ = -1;
  std::optional<int> status_;
  TempDir files_;
  std::filesystem::path out_, err_;
};

/// Polls `ready` every 5 ms for up to `timeout`; false on timeout.
inline bool WaitFor(const std::function<bool()>& ready, std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

/// Every file under dir whose name io::IsTemporaryName recognises.
inline std::vector<std::filesystem::path> TemporaryFilesUnder(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> found;
  std::error_code ec;
  if (!std::filesystem::exists(dir, ec)) return found;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (io::IsTemporaryName(e.path().filename().string())) found.push_back(e.path());
  }
  return found;
}

/// Files under dir (recursively) whose name ends with ext.
inline std::vector<std::filesystem::path> FilesUnder(const std::filesystem::path& dir, const std::string& ext) {
  std::vector<std::filesystem::path> found;
  std::error_code ec;
  if (!std::filesystem::exists(dir, ec)) return found;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (e.is_regular_file() && !io::IsTemporaryName(f) && f.size() >= ext.size() &&
        f.compare(f.size() - ext.size(), ext.size(), ext) == 0) {
      found.push_back(e.path());
    }
  }
  return found;
}

/// Bytes that files under dir take on a tmpfs: each rounded up to 4 KiB pages.
inline uintmax_t PagesBytesUnder(const std::filesystem::path& dir) {
  uintmax_t total = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) total += (e.file_size() + 4095) / 4096 * 4096;
  }
  return total;
}

/// A tmpfs of a given size mounted on a fresh folder, unmounted and removed
/// on destruction. mounted() is false (and why() says why) where mounting is
/// not allowed (not root, no CAP_SYS_ADMIN, a restricted container).
class SmallTmpfs {
 public:
  SmallTmpfs(const std::string& name, uintmax_t bytes) : dir_("tmpfs_" + name) {
    const std::string opts = "size=" + std::to_string(bytes) + ",mode=0755";
    if (::mount("tmpfs", dir_.path().c_str(), "tmpfs", MS_NOSUID | MS_NODEV, opts.c_str()) == 0) {
      mounted_ = true;
    } else {
      why_ = "cannot mount a tmpfs on " + dir_.string() + " (" + std::strerror(errno) +
             "): the out-of-space tests need root or CAP_SYS_ADMIN";
    }
  }
  ~SmallTmpfs() {
    if (mounted_) ::umount2(dir_.path().c_str(), MNT_DETACH);  // then dir_ removes the folder
  }
  SmallTmpfs(const SmallTmpfs&) = delete;
  SmallTmpfs& operator=(const SmallTmpfs&) = delete;

  bool mounted() const { return mounted_; }
  const std::string& why() const { return why_; }
  const std::filesystem::path& dir() const { return dir_.path(); }

 private:
  TempDir dir_;
  bool mounted_ = false;
  std::string why_;
};

}  // namespace uavform::test
