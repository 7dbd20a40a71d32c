#pragma once
/// @file atomic_write.hpp
/// Every file uavform writes (run outputs, frames, stills, videos, figures,
/// reports, study results) is written under a temporary name beside its
/// destination and renamed into place, so a reader never sees half a file
/// and a failed write leaves nothing behind.
///
///  - The temporary name is unique (mkstemps: DIR/.STEM.uavform-XXXXXX.tmp.EXT), so
///    two processes or threads writing the same destination never share a
///    temporary file; the last rename wins, whole.
///  - The data is fsync'ed before the rename and the folder after it, so a
///    power cut leaves the old file or the new one, never an empty file
///    under the final name.
///  - std::filesystem::rename is atomic within one file system (POSIX
///    rename(2)), and the temporary sits in the same folder.
///  - A writer holds flock(LOCK_EX) on its temporary (file or staging
///    folder) until it commits or removes it. A process killed with SIGKILL
///    leaves its temporary, unlocked: the next uavform that makes a
///    temporary in that folder removes it (RemoveStaleTemporaries), and
///    never one that a live writer holds.

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <functional>
#include <string>
#include <string_view>

namespace uavform::io {

/// Creates an empty file with a unique temporary name beside path:
/// DIR/.STEM.uavform-XXXXXX.tmp.EXT (the extension is kept, for writers that choose a
/// format by it, such as ffmpeg). Throws BadInput when path is something
/// other than a regular file (a link, folder, FIFO or device, which the
/// rename would replace), std::runtime_error naming `who` otherwise.
std::filesystem::path CreateTemporaryBeside(const std::filesystem::path& path, std::string_view who);

/// True for a name CreateTemporaryBeside or StagingFolder makes
/// (".STEM.uavform-XXXXXX.tmp[.EXT]", XXXXXX six letters or digits): the
/// mark keeps a user's own hidden ".notes.abcdef.tmp" out of the sweep.
bool IsTemporaryName(const std::string& filename);

/// Removes the temporaries of dead writers in dir (files and staging folders
/// named as IsTemporaryName says): those no process holds locked and that
/// were last written at least min_age ago (a writer locks its temporary a
/// moment after making it; the margin also covers a file system whose locks
/// a writer on another machine might not share). Returns how many it removed. CreateTemporaryBeside
/// and StagingFolder call it for their folder, once per folder and process.
int RemoveStaleTemporaries(const std::filesystem::path& dir, std::chrono::seconds min_age = std::chrono::seconds(60));

/// A folder filled under a unique temporary name beside its destination
/// (DIR/.STEM.uavform-XXXXXX.tmp) and put in place by Replace(): until then an
/// existing folder of that name is untouched. Destroyed without Replace()
/// (an exception, an interruption), it removes the temporary folder and
/// everything in it.
class StagingFolder {
 public:
  /// Creates DIR/.STEM.uavform-XXXXXX.tmp for destination DIR/STEM; throws naming
  /// `who` and the reason.
  StagingFolder(const std::filesystem::path& destination, std::string who);
  ~StagingFolder();
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }

  /// Moves an existing destination aside, renames the staged folder onto
  /// it, removes the old one and syncs the parent folder. If the second
  /// rename fails, the old folder is moved back before the error is thrown.
  void Replace();

 private:
  std::filesystem::path destination_, path_;
  std::string who_;
  bool done_ = false;
};

/// fsync of a file or folder by path; throws naming `who` and the reason.
void SyncPath(const std::filesystem::path& p, std::string_view who);

/// Renames tmp onto path after fsync'ing tmp, then fsyncs the folder.
/// Throws naming `who`; on failure tmp is removed and path is left as it was.
void CommitTemporary(const std::filesystem::path& tmp, const std::filesystem::path& path, std::string_view who);

/// Calls write(tmp) with a fresh temporary tmp beside path (it exists, empty,
/// and the writer may truncate or replace it), then commits it onto path. If
/// write throws, leaves an empty file, or the commit fails, tmp is removed and
/// a std::runtime_error names `who`, the file and the reason; an existing
/// file at path is left as it was.
void WriteAtomically(const std::filesystem::path& path, std::string_view who,
                     const std::function<void(const std::filesystem::path& tmp)>& write);

/// WriteAtomically for a file whose whole content is text.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view text, std::string_view who = "WriteFileAtomic()");

/// A file written in pieces (a streamed CSV) under a temporary name and
/// renamed into place by Commit(). Writes go through a fixed buffer, so the
/// memory used does not grow with the file. Every kWritebackBytes written,
/// the kernel is asked to start writing them to the disk
/// (sync_file_range(SYNC_FILE_RANGE_WRITE), which does not wait), so the
/// fsync of Finish() only waits for the tail and the dirty page cache stays
/// bounded however long the file. Destroyed without Commit() (an exception,
/// an interruption), it removes its temporary file.
class StreamingFile {
 public:
  /// Small enough to stay in the cache between formatting and write(2).
  static constexpr size_t kBufferBytes = 256 << 10;
  static constexpr size_t kWritebackBytes = 1 << 20;

  StreamingFile(std::filesystem::path path, std::string who);
  ~StreamingFile();
  StreamingFile(const StreamingFile&) = delete;
  StreamingFile& operator=(const StreamingFile&) = delete;

  /// Room for at least n more bytes at the returned pointer; call Advance(k)
  /// with the k <= n bytes written there.
  char* Reserve(size_t n) {
    if (capacity_ - used_ < n) Flush(n);
    return buffer_.get() + used_;
  }
  void Advance(size_t k) { used_ += k; }
  void Append(std::string_view s) {
    char* p = Reserve(s.size());
    s.copy(p, s.size());
    Advance(s.size());
  }

  /// Writes what is buffered, fsyncs, closes and renames onto the final
  /// path. Throws naming the file and the system's reason (e.g. "No space
  /// left on device"); the temporary is then removed.
  void Commit();
  /// Writes what is buffered, fsyncs and closes, but does not rename yet:
  /// for sets of files that must all be complete before any is replaced
  /// (Finish() each, then Commit() each). Throws as Commit() does.
  std::filesystem::path Finish();

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& temporary() const { return tmp_; }

 private:
  void Flush(size_t need);
  [[noreturn]] void Fail(const std::string& what, int err);

  std::filesystem::path path_, tmp_;
  std::string who_;
  int fd_ = -1;
  bool done_ = false;
  std::unique_ptr<char[]> buffer_;  ///< capacity_ bytes, not zeroed: only [0, used_) is ever read
  size_t capacity_ = 0, used_ = 0;
  off_t written_ = 0, writeback_from_ = 0;  ///< bytes written to fd_; start of the range not yet handed to writeback
};

}  // namespace uavform::io
