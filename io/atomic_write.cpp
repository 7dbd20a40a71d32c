#include "io/atomic_write.hpp"
#include "io/bad_input.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

namespace uavform::io {

namespace fs = std::filesystem;

namespace {

std::string Why(int err) { return std::strerror(err); }

[[noreturn]] void Throw(std::string_view who, const std::string& what) {
  throw std::runtime_error(std::string(who) + ": " + what);
}

// The temporaries this process is writing, each with an open descriptor
// holding flock(LOCK_EX): the kernel drops the lock when the process ends,
// however it ends (kill -9 too), which is how a later process tells a dead
// writer's temporary from a live one's.
struct HeldTemporaries {
  std::mutex mu;
  std::map<std::string, int> fds;
  std::set<std::string> swept;  // folders already cleared of stale temporaries
};
HeldTemporaries& Held() {
  static HeldTemporaries h;
  return h;
}

void Hold(const fs::path& p, int fd) {
  ::flock(fd, LOCK_EX | LOCK_NB);  // a fresh file: nobody else holds it
  std::lock_guard<std::mutex> lock(Held().mu);
  Held().fds[p.string()] = fd;
}

void Release(const fs::path& p) {
  std::lock_guard<std::mutex> lock(Held().mu);
  const auto it = Held().fds.find(p.string());
  if (it == Held().fds.end()) return;
  ::close(it->second);
  Held().fds.erase(it);
}

bool HeldHere(const fs::path& p) {
  std::lock_guard<std::mutex> lock(Held().mu);
  return Held().fds.count(p.string()) > 0;
}

void RemoveQuietly(const fs::path& p) {
  std::error_code ignored;
  fs::remove(p, ignored);
  Release(p);
}

// Once per folder and process: the first temporary made in a folder clears
// it of the stale ones (io::RemoveStaleTemporaries).
void SweepOnce(const fs::path& dir) {
  {
    std::lock_guard<std::mutex> lock(Held().mu);
    if (!Held().swept.insert(dir.string()).second) return;
  }
  RemoveStaleTemporaries(dir);
}

fs::path FolderOf(const fs::path& path) { return path.parent_path().empty() ? fs::path(".") : path.parent_path(); }

}  // namespace

int RemoveStaleTemporaries(const fs::path& dir, std::chrono::seconds min_age) {
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) return 0;
  int removed = 0;
  const auto now = fs::file_time_type::clock::now();
  for (const fs::directory_entry& e : it) {
    const fs::path p = e.path();
    if (!IsTemporaryName(p.filename().string()) || HeldHere(p)) continue;
    const fs::file_status st = fs::symlink_status(p, ec);
    if (ec || !(fs::is_regular_file(st) || fs::is_directory(st))) continue;
    // Young ones are left: a writer locks its temporary a moment after making it.
    const auto mtime = fs::last_write_time(p, ec);
    if (ec || now - mtime < min_age) continue;
    const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | (fs::is_directory(st) ? O_DIRECTORY : 0));
    if (fd < 0) continue;
    const bool dead = ::flock(fd, LOCK_EX | LOCK_NB) == 0;  // a live writer holds it
    if (dead) {
      fs::remove_all(p, ec);
      removed += !ec;
    }
    ::close(fd);
  }
  return removed;
}

fs::path CreateTemporaryBeside(const fs::path& path, std::string_view who) {
  // The rename that commits the file would replace whatever is at path: a
  // symbolic link (not its target), a FIFO, a device node (as root). Only a
  // regular file, or nothing, is replaced.
  std::error_code sec;
  const fs::file_status st = fs::symlink_status(path, sec);
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    const char* what = fs::is_symlink(st) ? "a symbolic link" : fs::is_directory(st) ? "a folder" : "a device, FIFO or socket";
    throw BadInput(std::string(who) + ": cannot write " + path.string() + ": it is " + what +
                   ", not a regular file; give the path of a file");
  }
  const std::string ext = path.extension().string();
  const std::string suffix = ".tmp" + ext;
  const fs::path pattern = path.parent_path() / ("." + path.stem().string() + ".uavform-XXXXXX" + suffix);
  const std::string text = pattern.string();
  std::vector<char> name(text.begin(), text.end());
  name.push_back('\0');
  SweepOnce(FolderOf(path));
  // O_CLOEXEC: a child (ffmpeg) must not inherit the lock and keep it after we end.
  const int fd = ::mkostemps(name.data(), static_cast<int>(suffix.size()), O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    std::error_code ec;
    const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    if (err == ENOENT && !fs::exists(dir, ec)) Throw(who, "cannot write " + path.string() + ": the folder " + dir.string() + " does not exist");
    Throw(who, "cannot write " + path.string() + ": " + Why(err));
  }
  // mkstemps makes the file 0600; outputs are ordinary readable files.
  ::fchmod(fd, 0644);
  Hold(fs::path(name.data()), fd);  // until it is committed or removed
  return fs::path(name.data());
}

bool IsTemporaryName(const std::string& f) {
  // .STEM.uavform-XXXXXX.tmp[.EXT], XXXXXX six letters or digits
  static constexpr std::string_view kMark = ".uavform-";
  if (f.empty() || f[0] != '.') return false;
  const size_t m = f.rfind(kMark);
  if (m == std::string::npos || m == 0) return false;
  const size_t x = m + kMark.size();
  if (f.size() < x + 10) return false;
  for (size_t k = x; k < x + 6; ++k) {
    if (!std::isalnum(static_cast<unsigned char>(f[k]))) return false;
  }
  if (f.compare(x + 6, 4, ".tmp") != 0) return false;
  return f.size() == x + 10 || f[x + 10] == '.';
}

void SyncPath(const fs::path& p, std::string_view who) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) Throw(who, "cannot open " + p.string() + " to sync it: " + Why(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // Some file systems cannot sync folders (EINVAL); the data itself was synced.
  if (rc != 0 && err != EINVAL) Throw(who, "cannot sync " + p.string() + ": " + Why(err));
}

namespace {

// Renames the synced tmp onto path and syncs the folder.
void RenameSynced(const fs::path& tmp, const fs::path& path, std::string_view who) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    RemoveQuietly(tmp);
    Throw(who, "cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
  }
  Release(tmp);
  const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  SyncPath(dir, who);
}

// A path DIR/.STEM.XXXXXX.tmp that does not exist yet, for a folder.
fs::path UniqueFolderBeside(const fs::path& destination) {
  static constexpr char kChars[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::random_device rd;
  for (;;) {
    std::string x(6, 'x');
    for (char& c : x) c = kChars[rd() % (sizeof kChars - 1)];
    const fs::path p = destination.parent_path() / ("." + destination.filename().string() + ".uavform-" + x + ".tmp");
    std::error_code ec;
    if (!fs::exists(p, ec) && !ec) return p;
  }
}

}  // namespace

StagingFolder::StagingFolder(const fs::path& destination, std::string who)
    : destination_(destination), who_(std::move(who)) {
  SweepOnce(FolderOf(destination_));
  for (;;) {
    path_ = UniqueFolderBeside(destination_);
    std::error_code ec;
    if (fs::create_directory(path_, ec)) break;
    if (ec) Throw(who_, "cannot create the folder " + path_.string() + ": " + ec.message());
  }
  const int fd = ::open(path_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) Hold(path_, fd);
}

StagingFolder::~StagingFolder() {
  Release(path_);
  if (done_) return;
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

void StagingFolder::Replace() {
  std::error_code ec;
  fs::path aside;
  // symlink_status: a link (even a dangling one) is replaced, not followed.
  if (fs::exists(fs::symlink_status(destination_, ec))) {
    aside = UniqueFolderBeside(destination_);
    fs::rename(destination_, aside, ec);
    if (ec) Throw(who_, "cannot move " + destination_.string() + " aside to replace it: " + ec.message());
  }
  fs::rename(path_, destination_, ec);
  if (ec) {
    const std::string why = ec.message();
    if (!aside.empty()) fs::rename(aside, destination_, ec);
    Throw(who_, "cannot rename " + path_.string() + " to " + destination_.string() + ": " + why);
  }
  done_ = true;
  if (!aside.empty()) fs::remove_all(aside, ec);
  const fs::path parent = destination_.parent_path().empty() ? fs::path(".") : destination_.parent_path();
  SyncPath(parent, who_);
}

void CommitTemporary(const fs::path& tmp, const fs::path& path, std::string_view who) {
  try {
    SyncPath(tmp, who);
  } catch (...) {
    RemoveQuietly(tmp);
    throw;
  }
  RenameSynced(tmp, path, who);
}

void WriteAtomically(const fs::path& path, std::string_view who, const std::function<void(const fs::path& tmp)>& write) {
  const fs::path tmp = CreateTemporaryBeside(path, who);
  try {
    write(tmp);
  } catch (...) {
    RemoveQuietly(tmp);
    throw;
  }
  std::error_code ec;
  if (!fs::is_regular_file(tmp, ec) || fs::file_size(tmp, ec) == 0 || ec) {
    RemoveQuietly(tmp);
    Throw(who, "nothing was written to " + tmp.string());
  }
  CommitTemporary(tmp, path, who);
}

void WriteFileAtomic(const fs::path& path, std::string_view text, std::string_view who) {
  StreamingFile f(path, std::string(who));
  f.Append(text);
  f.Commit();
}

StreamingFile::StreamingFile(fs::path path, std::string who) : path_(std::move(path)), who_(std::move(who)) {
  tmp_ = CreateTemporaryBeside(path_, who_);
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    RemoveQuietly(tmp_);
    Throw(who_, "cannot write " + tmp_.string() + ": " + Why(err));
  }
  buffer_.reset(new char[kBufferBytes]);
  capacity_ = kBufferBytes;
}

StreamingFile::~StreamingFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!done_) RemoveQuietly(tmp_);
}

void StreamingFile::Fail(const std::string& what, int err) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  done_ = true;
  RemoveQuietly(tmp_);
  Throw(who_, what + " " + path_.string() + ": " + Why(err));
}

void StreamingFile::Flush(size_t need) {
  size_t off = 0;
  while (off < used_) {
    const ssize_t n = ::write(fd_, buffer_.get() + off, used_ - off);
    if (n < 0) {
      if (errno == EINTR) continue;
      Fail("cannot write", errno);
    }
    off += static_cast<size_t>(n);
  }
  written_ += static_cast<off_t>(used_);
  used_ = 0;
  if (written_ - writeback_from_ >= static_cast<off_t>(kWritebackBytes)) {
    // Advice only: a file system without it (or an error here) leaves the
    // work to the fsync of Finish(), which reports any real failure.
    ::sync_file_range(fd_, writeback_from_, written_ - writeback_from_, SYNC_FILE_RANGE_WRITE);
    writeback_from_ = written_;
  }
  if (need > capacity_) {
    buffer_.reset(new char[need]);
    capacity_ = need;
  }
}

fs::path StreamingFile::Finish() {
  Flush(0);
  if (::fsync(fd_) != 0) Fail("cannot sync", errno);
  if (::close(fd_) != 0) {
    fd_ = -1;
    Fail("cannot write", errno);
  }
  fd_ = -1;
  return tmp_;
}

void StreamingFile::Commit() {
  if (fd_ >= 0) Finish();  // synced: no second fsync of the same data
  done_ = true;
  RenameSynced(tmp_, path_, who_);
}

}  // namespace uavform::io
