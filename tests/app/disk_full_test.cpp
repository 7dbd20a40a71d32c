// Every writer on a full disk: a small tmpfs (mounted by the test, which
// needs root; skipped with the reason elsewhere) sized so that the writer
// under test is the one that runs out of space. Each must exit 1 with one
// line naming the file and "No space left on device", leave no partial or
// temporary file, and leave an earlier run folder complete and unchanged.
//
// Sizes come from the same command run first into an ordinary folder (the
// outputs are deterministic), counted in the 4 KiB pages tmpfs allocates.

#include <gtest/gtest.h>
#include <sys/statvfs.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include "process_util.hpp"
#include "image/png_io.hpp"

namespace uavform::test {
namespace {

namespace fs = std::filesystem;

constexpr uintmax_t kPage = 4096;

uintmax_t Pages(const fs::path& file) { return (fs::file_size(file) + kPage - 1) / kPage * kPage; }

fs::path WriteScene(const fs::path& dir, const std::string& name, double t_end_s) {
  const fs::path p = dir / (name + ".toml");
  char t[64];
  std::snprintf(t, sizeof t, "t_end_s = %.1f\n", t_end_s);
  std::ofstream(p) << Replace(SceneB(), "t_end_s = 20.0\n", t);
  return p;
}

// One line on stderr, exit 1, naming `file` (a regular expression) and the
// system's reason.
void ExpectOutOfSpace(const CliResult& r, const std::string& file) {
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(std::regex_match(r.err, std::regex("uavform: error: .*" + file + ".*: No space left on device\n")))
      << "expected one line naming " << file << ", got: " << r.err;
}

void ExpectEveryPngDecodes(const fs::path& dir) {
  for (const fs::path& p : FilesUnder(dir, ".png")) {
    try {
      image::ReadPng(p);
    } catch (const std::exception& e) {
      ADD_FAILURE() << p << " does not decode: " << e.what();
    }
  }
}

#define MOUNT_OR_SKIP(fs_var, name, bytes)            \
  SmallTmpfs fs_var(name, bytes);                     \
  if (!fs_var.mounted()) GTEST_SKIP() << fs_var.why()

class DiskFull : public ::testing::Test {
 protected:
  // A finished run folder of scene B (t_end_s) in an ordinary folder.
  fs::path Run(const std::string& name, double t_end_s) {
    const fs::path run = dir_ / name;
    const CliResult r = Exec("simulate " + WriteScene(dir_, name, t_end_s).string() + " --out " + run.string());
    EXPECT_EQ(r.status, 0) << r.err;
    return run;
  }
  const TempDir dir_{std::string("full_") + ::testing::UnitTest::GetInstance()->current_test_info()->name()};
};

TEST_F(DiskFull, TrajectoryCsvFailsWholeAndLeavesNoFolder) {
  MOUNT_OR_SKIP(t, "csv", 64 * kPage);  // 256 KiB; the 20 s trajectory is about 0.8 MB
  const fs::path out = t.dir() / "run";
  const CliResult r = Exec("simulate " + WriteScene(dir_, "b", 20.0).string() + " --out " + out.string());
  ExpectOutOfSpace(r, "run/trajectory\\.csv");
  EXPECT_TRUE(TemporaryFilesUnder(t.dir()).empty());
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DiskFull, SummaryJsonFailsAfterTheCsvsAndLeavesNothing) {
  const fs::path ref = Run("ref", 20.0);
  MOUNT_OR_SKIP(t, "json", Pages(ref / "trajectory.csv") + Pages(ref / "w.csv"));
  const fs::path out = t.dir() / "run";
  const CliResult r = Exec("simulate " + WriteScene(dir_, "ref", 20.0).string() + " --out " + out.string());
  ExpectOutOfSpace(r, "run/summary\\.json");
  EXPECT_TRUE(TemporaryFilesUnder(t.dir()).empty());
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DiskFull, AnEarlierRunFolderStaysCompleteUntilTheNewOneIs) {
  const fs::path small = Run("small", 2.0), big = Run("big", 20.0);
  const uintmax_t old_bytes = PagesBytesUnder(small);
  // Room for the old run and the new CSVs, not for the new summary.json;
  // then room for the old run and half the new trajectory.
  for (const auto& [room, failing] :
       {std::pair{old_bytes + Pages(big / "trajectory.csv") + Pages(big / "w.csv"), std::string("summary\\.json")},
        std::pair{old_bytes + Pages(big / "trajectory.csv") / 2, std::string("trajectory\\.csv")}}) {
    MOUNT_OR_SKIP(t, "over_" + std::to_string(room), room);
    const fs::path out = t.dir() / "run";
    ASSERT_EQ(Exec("simulate " + WriteScene(dir_, "small", 2.0).string() + " --out " + out.string()).status, 0);
    std::map<std::string, std::string> before;
    for (const char* f : {"trajectory.csv", "w.csv", "summary.json"}) before[f] = Slurp(out / f);
    const CliResult r = Exec("simulate " + WriteScene(dir_, "big", 20.0).string() + " --out " + out.string());
    ExpectOutOfSpace(r, "run/" + failing);
    EXPECT_TRUE(TemporaryFilesUnder(t.dir()).empty());
    for (const auto& [f, text] : before) EXPECT_TRUE(Slurp(out / f) == text) << f << " changed (" << failing << " failed)";
  }
}

TEST_F(DiskFull, FramesFailWithTheSystemsReasonAndStayWhole) {
  const fs::path run = Run("run", 2.0);
  MOUNT_OR_SKIP(t, "frames", 48 * kPage);
  const fs::path out = t.dir() / "r";
  const CliResult r = Exec("render " + run.string() + " --out " + out.string() + " --size 640x360 --view inertial --no-stills");
  ExpectOutOfSpace(r, "frames/inertial/frame_[0-9]{6}\\.png");
  EXPECT_TRUE(TemporaryFilesUnder(t.dir()).empty());
  ExpectEveryPngDecodes(out);
}

TEST_F(DiskFull, StillFailsAfterTheFrames) {
  const fs::path run = Run("run", 2.0), ref = dir_ / "ref";
  const std::string opts = " --size 320x180 --view inertial --no-stills";
  ASSERT_EQ(Exec("render " + run.string() + " --out " + ref.string() + opts).status, 0);
  MOUNT_OR_SKIP(t, "still", PagesBytesUnder(ref));
  const fs::path out = t.dir() / "r";
  const CliResult r = Exec("render " + run.string() + " --out " + out.string() + " --size 320x180 --view inertial");
  ExpectOutOfSpace(r, "r/inertial\\.png");
  EXPECT_TRUE(TemporaryFilesUnder(t.dir()).empty());
  EXPECT_FALSE(fs::exists(out / "inertial.png"));
  EXPECT_EQ(FilesUnder(out / "frames", ".png").size(), 61u);
  ExpectEveryPngDecodes(out);
}

TEST_F(DiskFull, VideoFailsOnOneLineAndLeavesNoPartialVideo) {
  const fs::path run = Run("run", 2.0), ref = dir_ / "ref";
  const std::string opts = " --size 320x180 --view inertial --no-stills";
  ASSERT_EQ(Exec("render " + run.string() + " --out " + ref.string() + opts + " --video").status, 0);
  // Room for the frames and half the video.
  MOUNT_OR_SKIP(t, "video", PagesBytesUnder(ref / "frames") + Pages(ref / "inertial.mp4") / kPage / 2 * kPage);
  const fs::path out = t.dir() / "r";
  const CliResult r = Exec("render " + run.string() + " --out " + out.string() + opts + " --video");
  ExpectOutOfSpace(r, "r/inertial\\.mp4");
  EXPECT_TRUE(TemporaryFilesUnder(t.dir()).empty());
  EXPECT_FALSE(fs::exists(out / "inertial.mp4"));
}

TEST_F(DiskFull, FiguresFailWithoutCommittingATruncatedFigure) {
  const fs::path run = Run("run", 20.0), ref = dir_ / "ref";
  ASSERT_EQ(Exec("figures " + run.string() + " --out " + ref.string()).status, 0);
  MOUNT_OR_SKIP(t, "figures", PagesBytesUnder(ref / "figures") / 2);
  const fs::path out = t.dir() / "f";
  const CliResult r = Exec("figures " + run.string() + " --out " + out.string());
  ExpectOutOfSpace(r, "f/figures/[a-z0-9_]+\\.(png|svg)");
  EXPECT_TRUE(TemporaryFilesUnder(t.dir()).empty());
  // What is there is whole: byte for byte the figure drawn with room to spare.
  int kept = 0;
  for (const auto& e : fs::directory_iterator(out / "figures")) {
    const std::string got = Slurp(e.path()), whole = Slurp(ref / "figures" / e.path().filename());
    EXPECT_TRUE(got == whole) << e.path() << " is not whole: " << got.size() << " of " << whole.size() << " bytes";
    ++kept;
  }
  EXPECT_GT(kept, 0);
  EXPECT_FALSE(fs::exists(out / "report.md"));
}

TEST_F(DiskFull, ReportFailsAfterTheFigures) {
  const fs::path run = Run("run", 20.0), ref = dir_ / "ref";
  ASSERT_EQ(Exec("figures " + run.string() + " --out " + ref.string()).status, 0);
  MOUNT_OR_SKIP(t, "report", PagesBytesUnder(ref / "figures"));
  const fs::path out = t.dir() / "f";
  const CliResult r = Exec("figures " + run.string() + " --out " + out.string());
  ExpectOutOfSpace(r, "f/report\\.md");
  EXPECT_TRUE(TemporaryFilesUnder(t.dir()).empty());
  EXPECT_FALSE(fs::exists(out / "report.md"));
}

// A merge that runs out of space while making the new kept runs leaves the
// previous merge whole, study.json and the old runs/ included.
TEST_F(DiskFull, StudyMergeKeepsThePreviousMerge) {
  std::ofstream(dir_ / "b.toml") << SceneB();
  std::ofstream(dir_ / "s.toml") << "name = \"full\"\nbase = \"b.toml\"\nsamples = 8\nseed = 3\n[random]\n"
                                    "\"uav.position_m\" = { jitter_normal_m = [5.0, 5.0, 2.0] }\n";
  const std::string study = (dir_ / "s.toml").string();
  // Sizes from the same study in an ordinary folder: merged keeping 1, then 4.
  const fs::path ref = dir_ / "ref";
  ASSERT_EQ(Exec("study " + study + " --out " + ref.string() + " --keep 1").status, 0);
  const uintmax_t first = PagesBytesUnder(ref);
  ASSERT_EQ(Exec("study merge " + ref.string() + " --keep 4").status, 0);
  const uintmax_t new_runs = PagesBytesUnder(ref / "runs");
  ASSERT_GT(new_runs, 4 * 64 * kPage);
  // Room for the first merge and half the new kept runs beside it.
  MOUNT_OR_SKIP(t, "merge", first + new_runs / 2);
  const fs::path out = t.dir() / "o";
  const CliResult r1 = Exec("study " + study + " --out " + out.string() + " --keep 1");
  ASSERT_EQ(r1.status, 0) << r1.err;
  std::map<std::string, std::string> before;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.is_regular_file()) before[fs::relative(e.path(), out).string()] = Slurp(e.path());
  }
  ASSERT_TRUE(before.count("study.json"));
  const CliResult r = Exec("study merge " + out.string() + " --keep 4");
  ExpectOutOfSpace(r, "o/\\.runs\\.uavform-[A-Za-z0-9]{6}\\.tmp/[0-9]+/[a-z]+\\.(csv|json|toml)");
  EXPECT_TRUE(TemporaryFilesUnder(t.dir()).empty());
  std::map<std::string, std::string> after;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.is_regular_file()) after[fs::relative(e.path(), out).string()] = Slurp(e.path());
  }
  EXPECT_EQ(after.size(), before.size());
  for (const auto& [f, text] : before) EXPECT_TRUE(after.count(f) && after[f] == text) << f << " changed or is gone";
}

// With no kept runs, a merge that runs out of space while writing its
// tables keeps study.json, results.csv and timings.csv: every new file is
// complete before anything of the previous merge is replaced.
TEST_F(DiskFull, StudyMergeOnAFullDiskKeepsStudyJson) {
  std::ofstream(dir_ / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 2.0");
  std::ofstream(dir_ / "s.toml") << "name = \"fullmerge\"\nbase = \"b.toml\"\nsamples = 40\nseed = 3\n[random]\n"
                                    "\"uav.position_m\" = { jitter_normal_m = [5.0, 5.0, 2.0] }\n";
  MOUNT_OR_SKIP(t, "merge_last", 16 << 20);
  const fs::path out = t.dir() / "o";
  const CliResult r1 = Exec("study " + (dir_ / "s.toml").string() + " --out " + out.string() + " --keep 0");
  ASSERT_EQ(r1.status, 0) << r1.err;
  std::map<std::string, std::string> before;
  for (const char* f : {"study.json", "results.csv", "timings.csv"}) before[f] = Slurp(out / f);
  // Fill the file system but for one page.
  struct statvfs v {};
  ASSERT_EQ(::statvfs(t.dir().c_str(), &v), 0);
  const uintmax_t free_bytes = static_cast<uintmax_t>(v.f_bavail) * v.f_frsize;
  ASSERT_GT(free_bytes, kPage);
  std::ofstream(t.dir() / "filler", std::ios::binary) << std::string(free_bytes - kPage, 'x');
  const CliResult r = Exec("study merge " + out.string() + " --keep 0");
  ExpectOutOfSpace(r, "o/((timings|results)\\.csv|study\\.json)");
  EXPECT_TRUE(TemporaryFilesUnder(t.dir()).empty());
  for (const auto& [f, text] : before) EXPECT_TRUE(fs::exists(out / f) && Slurp(out / f) == text) << f << " changed or is gone";
}

}  // namespace
}  // namespace uavform::test
