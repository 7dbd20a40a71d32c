// io/atomic_write.hpp: the destination appears whole or not at all.

#include "io/atomic_write.hpp"
#include "io/bad_input.hpp"
#include "../test_files.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <vector>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace uavform::io {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::Slurp;
using ::uavform::test::TempDir;

int EntriesIn(const fs::path& d) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  return n;
}

TEST(AtomicWrite, TemporarySitsBesideTheFileAndKeepsItsExtension) {
  const TempDir d("names");
  const fs::path a = CreateTemporaryBeside(d / "inertial.mp4", "test"), b = CreateTemporaryBeside(d / "inertial.mp4", "test");
  EXPECT_EQ(a.parent_path(), d);
  EXPECT_NE(a, b);  // unique
  const std::string f = a.filename().string();
  EXPECT_EQ(f.rfind(".inertial.", 0), 0u) << f;
  EXPECT_EQ(f.substr(f.size() - 8), ".tmp.mp4") << f;
  EXPECT_EQ(f.size(), std::string(".inertial.uavform-XXXXXX.tmp.mp4").size()) << f;
  EXPECT_TRUE(IsTemporaryName(f));
  EXPECT_TRUE(IsTemporaryName(CreateTemporaryBeside(d / "README", "test").filename().string()));
  EXPECT_FALSE(IsTemporaryName("inertial.mp4"));
  EXPECT_FALSE(IsTemporaryName(".hidden"));
  // A user's own hidden names that merely look temporary are not ours.
  for (const char* user : {".notes.abcdef.tmp", ".config.backup.tmp", ".x.uavform-abc.tmp", ".x.uavform-abcdef.tmpx",
                           ".x.uavform-ab_def.tmp", "x.uavform-abcdef.tmp"}) {
    EXPECT_FALSE(IsTemporaryName(user)) << user;
  }
  EXPECT_TRUE(IsTemporaryName(".runs.uavform-a1B2c3.tmp"));
  EXPECT_EQ(fs::status(a).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read);
}

// Two writers of one file at once leave one writer's bytes, whole, and no
// temporary: each writes its own temporary (with one fixed name such as
// .STEM.tmp.EXT they would share it and could leave a mix of both).
TEST(AtomicWrite, TwoWritersOfOneFileLeaveOneWholeFile) {
  const TempDir d("collide");
  const std::string a(3 << 20, 'a'), b(2 << 20, 'b');
  std::thread ta([&] {
    for (int i = 0; i < 8; ++i) WriteFileAtomic(d / "still.png", a);
  });
  std::thread tb([&] {
    for (int i = 0; i < 8; ++i) WriteFileAtomic(d / "still.png", b);
  });
  ta.join();
  tb.join();
  const std::string got = Slurp(d / "still.png");
  EXPECT_TRUE(got == a || got == b) << "a mix of two writers: " << got.size() << " bytes";
  EXPECT_EQ(EntriesIn(d), 1);
}

TEST(AtomicWrite, WritesTheTextAndLeavesNoTemporary) {
  const TempDir d("text");
  WriteFileAtomic(d / "a.csv", "t_s,x\n0,1\n");
  EXPECT_EQ(Slurp(d / "a.csv"), "t_s,x\n0,1\n");
  WriteFileAtomic(d / "a.csv", "replaced");
  EXPECT_EQ(Slurp(d / "a.csv"), "replaced");
  EXPECT_EQ(EntriesIn(d), 1);
}

TEST(AtomicWrite, AFailingWriterLeavesTheOldFileAndNoTemporary) {
  const TempDir d("fail");
  WriteFileAtomic(d / "f.png", "old");
  EXPECT_THROW(WriteAtomically(d / "f.png", "test",
                               [](const fs::path& tmp) {
                                 std::ofstream(tmp) << "half";
                                 throw std::runtime_error("disk full");
                               }),
               std::runtime_error);
  EXPECT_EQ(Slurp(d / "f.png"), "old");
  EXPECT_EQ(EntriesIn(d), 1);
}

TEST(AtomicWrite, AWriterThatWritesNothingIsAnErrorNamingTheCaller) {
  const TempDir d("nothing");
  try {
    WriteAtomically(d / "g.svg", "PlotFigure(g)", [](const fs::path&) {});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("PlotFigure(g): nothing was written to " + (d / ".g.").string(), 0), 0u) << m;
    EXPECT_EQ(m.substr(m.size() - 8), ".tmp.svg") << m;
  }
  EXPECT_EQ(EntriesIn(d), 0);
}

TEST(AtomicWrite, AMissingFolderIsAnErrorNamingTheFile) {
  const TempDir tmp("missing");
  const fs::path d = tmp / "no" / "such";
  try {
    WriteFileAtomic(d / "w.csv", "x", "WriteRunOutputs()");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    // The file asked for, not its temporary name.
    EXPECT_EQ(m, "WriteRunOutputs(): cannot write " + (d / "w.csv").string() + ": the folder " + d.string() + " does not exist");
  }
}

// Only a regular file is replaced: a symbolic link, a folder, a FIFO or a
// device at the path is refused and left as it is. A rename over whatever is
// there would turn /dev/full (`study scene DIR 1 --out /dev/full` as root)
// into a text file, and a symbolic link into a file beside its target.
TEST(AtomicWrite, OnlyARegularFileIsReplaced) {
  const TempDir d("special");
  std::ofstream(d / "target.txt") << "the target";
  fs::create_symlink(d / "target.txt", d / "link.txt");
  fs::create_directory(d / "folder.txt");
  ASSERT_EQ(::mkfifo((d / "fifo.txt").c_str(), 0644), 0);
  for (const auto& [name, what] : {std::pair{"link.txt", "a symbolic link"}, std::pair{"folder.txt", "a folder"},
                                   std::pair{"fifo.txt", "a device, FIFO or socket"}}) {
    try {
      WriteFileAtomic(d / name, "new text", "StudyScene()");
      ADD_FAILURE() << name << ": no exception";
    } catch (const BadInput& e) {
      EXPECT_EQ(std::string(e.what()), "StudyScene(): cannot write " + (d / name).string() + ": it is " + what +
                                           ", not a regular file; give the path of a file");
    }
  }
  EXPECT_TRUE(fs::is_symlink(d / "link.txt"));
  EXPECT_EQ(Slurp(d / "target.txt"), "the target");
  EXPECT_TRUE(fs::is_fifo(d / "fifo.txt"));
  EXPECT_EQ(EntriesIn(d), 4);  // no temporary left
  // A regular file is replaced.
  WriteFileAtomic(d / "target.txt", "replaced", "StudyScene()");
  EXPECT_EQ(Slurp(d / "target.txt"), "replaced");
}

// The temporaries in dir, by name.
std::vector<std::string> Temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (IsTemporaryName(e.path().filename().string())) out.push_back(e.path().filename().string());
  }
  return out;
}

void MakeOld(const fs::path& p) { fs::last_write_time(p, fs::file_time_type::clock::now() - std::chrono::hours(1)); }

// A writer killed with SIGKILL leaves its temporary (a file, or a staging
// folder with files in it); the next temporary made in that folder removes
// it. A live writer's temporary, a young one and this process's own stay.
TEST(StaleTemporaries, ADeadWritersAreRemovedALiveWritersKept) {
  const TempDir dir("stale");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t dead = fork();
  if (dead == 0) {
    CreateTemporaryBeside(dir / "trajectory.csv", "test");
    StagingFolder staged(dir / "runs", "test");
    std::ofstream(staged.path() / "trajectory.csv") << "t_s\n";
    _exit(0);  // no destructor runs: as after kill -9
  }
  const pid_t live = fork();
  if (live == 0) {
    CreateTemporaryBeside(dir / "w.csv", "test");
    char c = 'r';
    if (write(ready[1], &c, 1) != 1) _exit(1);
    pause();
    _exit(0);
  }
  // However the test ends, the paused writer goes with it.
  struct Reaper {
    pid_t pid;
    ~Reaper() {
      if (pid > 0 && kill(pid, SIGKILL) == 0) waitpid(pid, nullptr, 0);
    }
  } reaper{live};
  int status = 0;
  ASSERT_EQ(waitpid(dead, &status, 0), dead);
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  ASSERT_EQ(Temporaries(dir).size(), 3u);
  const fs::path own = CreateTemporaryBeside(dir / "summary.json", "test");
  EXPECT_EQ(RemoveStaleTemporaries(dir), 0) << "all young";
  for (const std::string& t : Temporaries(dir)) MakeOld(dir / t);
  EXPECT_EQ(RemoveStaleTemporaries(dir), 2) << "the dead writer's file and folder";
  std::vector<std::string> left = Temporaries(dir);
  std::sort(left.begin(), left.end());
  ASSERT_EQ(left.size(), 2u);
  EXPECT_EQ(left[0].rfind(".summary.", 0), 0u) << "this process's own";
  EXPECT_EQ(left[1].rfind(".w.", 0), 0u) << "the live writer's";
  kill(live, SIGKILL);
  ASSERT_EQ(waitpid(live, &status, 0), live);
  reaper.pid = -1;  // reaped
  EXPECT_EQ(RemoveStaleTemporaries(dir), 1) << "dead now";
  fs::remove(own);
  close(ready[0]);
  close(ready[1]);
}

// A user's own hidden files and folders named like temporaries (the
// pattern before the uavform- mark) are never touched, however old.
TEST(StaleTemporaries, AUsersOwnHiddenFilesAreLeft) {
  const TempDir dir("stale_user");
  fs::create_directories(dir / ".config.backup.tmp" / "sub");
  std::ofstream(dir / ".config.backup.tmp" / "sub" / "file") << "secret\n";
  std::ofstream(dir / ".notes.abcdef.tmp") << "notes\n";
  MakeOld(dir / ".config.backup.tmp");
  MakeOld(dir / ".notes.abcdef.tmp");
  EXPECT_EQ(RemoveStaleTemporaries(dir), 0);
  WriteFileAtomic(dir / "v3.toml", "x = 1\n", "test");
  EXPECT_TRUE(fs::exists(dir / ".config.backup.tmp" / "sub" / "file"));
  EXPECT_TRUE(fs::exists(dir / ".notes.abcdef.tmp"));
}

// The sweep comes with the next write into the folder, by itself.
TEST(StaleTemporaries, TheNextWriteIntoTheFolderSweepsIt) {
  const TempDir dir("stale_next");
  const pid_t dead = fork();
  if (dead == 0) {
    CreateTemporaryBeside(dir / "results.csv", "test");
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(dead, &status, 0), dead);
  ASSERT_EQ(Temporaries(dir).size(), 1u);
  MakeOld(dir / Temporaries(dir)[0]);
  WriteFileAtomic(dir / "study.json", "{}\n", "test");
  EXPECT_TRUE(Temporaries(dir).empty());
  EXPECT_EQ(Slurp(dir / "study.json"), "{}\n");
}

}  // namespace
}  // namespace uavform::io
