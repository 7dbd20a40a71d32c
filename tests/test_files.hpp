#pragma once
// Files for tests: a fresh folder of their own and a file's bytes. Shared by
// every test executable (include it by its relative path).

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace uavform::test {

namespace detail {
/// An empty folder under the temporary directory, named after the test and
/// this process (ctest runs each test in a process of its own).
inline std::filesystem::path MakeEmptyFolder(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("uavform_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}
}  // namespace detail

/// A fresh empty folder under the temporary directory, named after `name`
/// and this process (ctest runs each test in a process of its own), that is
/// removed with everything in it when the test ends, however it ends (a
/// failed ASSERT returns early). The one way tests make a temporary folder.
/// Movable (so that a helper can return one, or a struct holding one); the
/// moved-from object removes nothing. With UAVFORM_KEEP_TEST_OUTPUT set in
/// the environment the folder is kept, to look at what a test wrote.
class TempDir {
 public:
  explicit TempDir(const std::string& name) : path_(detail::MakeEmptyFolder(name)) {}
  ~TempDir() {
    if (path_.empty() || std::getenv("UAVFORM_KEEP_TEST_OUTPUT")) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  TempDir(TempDir&& other) noexcept : path_(std::move(other.path_)) { other.path_.clear(); }
  TempDir& operator=(TempDir&&) = delete;
  const std::filesystem::path& path() const { return path_; }
  operator const std::filesystem::path&() const { return path_; }
  std::filesystem::path operator/(const std::filesystem::path& p) const { return path_ / p; }
  std::string string() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

/// The bytes of a file ("" if it cannot be read).
inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// A FIFO at `path` for a test that expects it to be refused unread. Should
/// the code under test open it anyway (and block), from 5 s on a writer and
/// a reader come and go every 50 ms, so that it reads an empty file or
/// writes to a closed one, and the test fails instead of hanging.
class FifoThatUnblocks {
 public:
  explicit FifoThatUnblocks(const std::filesystem::path& path) : path_(path) {
    std::filesystem::remove(path_);
    ok_ = ::mkfifo(path_.c_str(), 0600) == 0;
    writer_ = std::thread([this] {
      const auto start = std::chrono::steady_clock::now();
      while (!done_) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        if (std::chrono::steady_clock::now() - start < std::chrono::seconds(5)) continue;
        for (const int mode : {O_WRONLY, O_RDONLY}) {  // a writer opens only with a reader waiting
          const int fd = ::open(path_.c_str(), mode | O_NONBLOCK);
          if (fd >= 0) ::close(fd);
        }
      }
    });
  }
  ~FifoThatUnblocks() {
    done_ = true;
    writer_.join();
  }
  FifoThatUnblocks(const FifoThatUnblocks&) = delete;
  FifoThatUnblocks& operator=(const FifoThatUnblocks&) = delete;
  bool ok() const { return ok_; }

 private:
  std::filesystem::path path_;
  bool ok_ = false;
  std::atomic<bool> done_{false};
  std::thread writer_;
};

}  // namespace uavform::test
