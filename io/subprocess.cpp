#include "io/subprocess.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>

#include "io/interrupt.hpp"

extern "C" char** environ;

namespace uavform::io {
namespace {

constexpr size_t kKeptOutput = 65536;  // the end is where a failing program says why

// A file descriptor with one owner.
class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  ~Fd() { Close(); }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

// posix_spawn_file_actions_t with one owner.
class SpawnActions {
 public:
  SpawnActions() { posix_spawn_file_actions_init(&a_); }
  ~SpawnActions() { posix_spawn_file_actions_destroy(&a_); }
  SpawnActions(const SpawnActions&) = delete;
  SpawnActions& operator=(const SpawnActions&) = delete;
  posix_spawn_file_actions_t* get() { return &a_; }

 private:
  posix_spawn_file_actions_t a_;
};

// Stops a child uavform was told to stop for: SIGTERM, SIGKILL after 2 s.
void Stop(pid_t pid) {
  ::kill(pid, SIGTERM);
  int st = 0;
  for (int i = 0; i < 40; ++i) {
    if (::waitpid(pid, &st, WNOHANG) == pid) return;
    ::poll(nullptr, 0, 50);
  }
  ::kill(pid, SIGKILL);
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
}

}  // namespace

int ChildResult::exit_code() const { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

ChildResult RunProgram(const std::vector<std::string>& args, const std::string& who) {
  if (args.empty()) throw std::logic_error(who + ": RunProgram() needs a program to run");
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(who + ": cannot create a pipe: " + std::strerror(errno));
  Fd read_end(fds[0]), write_end(fds[1]);
  SpawnActions actions;
  posix_spawn_file_actions_addopen(actions.get(), STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  // dup2 clears O_CLOEXEC on the child's 1 and 2.
  posix_spawn_file_actions_adddup2(actions.get(), write_end.get(), STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(actions.get(), write_end.get(), STDERR_FILENO);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (const int rc = ::posix_spawn(&pid, argv[0], actions.get(), nullptr, argv.data(), environ); rc != 0) {
    throw std::runtime_error(who + ": cannot start " + args[0] + ": " + std::strerror(rc));
  }
  write_end.Close();  // the child holds the only write end now: EOF when it exits
  ChildResult r;
  for (;;) {
    if (const int sig = InterruptSignal()) {
      Stop(pid);
      throw Interrupted(sig);
    }
    if (read_end.get() < 0) {
      if (::waitpid(pid, &r.status, WNOHANG) == pid) return r;
      ::poll(nullptr, 0, 50);
      continue;
    }
    pollfd p{read_end.get(), POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;  // timeout, or EINTR from the signal
    char buf[4096];
    const ssize_t n = ::read(read_end.get(), buf, sizeof buf);
    if (n > 0) {
      r.output.append(buf, static_cast<size_t>(n));
      if (r.output.size() > kKeptOutput) r.output.erase(0, r.output.size() - kKeptOutput);
    } else if (n == 0 || errno != EINTR) {
      read_end.Close();
    }
  }
}

std::string OneLine(const std::string& text, size_t max_chars) {
  std::string o;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) o += (o.empty() ? "" : "; ") + line;
    start = end + 1;
  }
  if (o.size() > max_chars) o = "..." + o.substr(o.size() - max_chars);
  return o;
}

std::string DescribeWaitStatus(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

}  // namespace uavform::io
