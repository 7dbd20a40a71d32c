// SIGINT and SIGTERM sent to the real uavform binary half-way through its
// work: the files finished before the signal are whole (every PNG decodes,
// an earlier run folder is unchanged byte for byte), no temporary file is
// left, a running ffmpeg is stopped, and uavform says "uavform: interrupted"
// on one line and exits with 128 + the signal.

#include <gtest/gtest.h>

#include <csignal>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "process_util.hpp"
#include "image/png_io.hpp"

namespace uavform::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kInterrupted = "uavform: interrupted\n";

// Scene B flown for t_end_s.
fs::path WriteScene(const fs::path& dir, double t_end_s) {
  const fs::path p = dir / "scene.toml";
  char t[64];
  std::snprintf(t, sizeof t, "t_end_s = %.1f\n", t_end_s);
  std::ofstream(p) << Replace(SceneB(), "t_end_s = 20.0\n", t);
  return p;
}

// A finished run folder of scene B (t_end_s), for the render and figures tests.
fs::path MakeRunFolder(const fs::path& dir, double t_end_s) {
  const fs::path run = dir / "run";
  const CliResult r = Exec("simulate " + WriteScene(dir, t_end_s).string() + " --out " + run.string());
  EXPECT_EQ(r.status, 0) << r.err;
  return run;
}

bool HasTemporary(const fs::path& dir, const std::string& prefix) {
  for (const fs::path& p : TemporaryFilesUnder(dir)) {
    if (p.filename().string().rfind(prefix, 0) == 0) return true;
  }
  return false;
}

int ExpectedCode(int sig) { return 128 + sig; }

void ExpectEveryPngDecodes(const fs::path& dir, size_t at_least) {
  const std::vector<fs::path> pngs = FilesUnder(dir, ".png");
  EXPECT_GE(pngs.size(), at_least);
  for (const fs::path& p : pngs) {
    try {
      const image::RgbImage img = image::ReadPng(p);
      EXPECT_GT(img.width, 0) << p;
    } catch (const std::exception& e) {
      ADD_FAILURE() << p << " does not decode: " << e.what();
    }
  }
}

class Interrupt : public ::testing::TestWithParam<int> {};

TEST_P(Interrupt, SimulateRemovesItsTemporariesAndLeavesNoFolder) {
  const int sig = GetParam();
  const TempDir dir("int_sim_" + std::to_string(sig));
  const fs::path scene = WriteScene(dir, 5000.0), out = dir / "out";
  Child c({"simulate", scene.string(), "--out", out.string()});
  ASSERT_TRUE(c.started());
  // Mid-way: the streamed trajectory has passed 1 MB.
  ASSERT_TRUE(WaitFor([&] {
    for (const fs::path& p : TemporaryFilesUnder(out)) {
      std::error_code ec;
      if (p.filename().string().rfind(".trajectory.", 0) == 0 && fs::file_size(p, ec) > (1u << 20)) return true;
    }
    return !c.Running();
  }));
  ASSERT_TRUE(c.Running()) << "finished before it could be interrupted: " << c.Stderr();
  c.Signal(sig);
  EXPECT_EQ(c.ExitCode(), ExpectedCode(sig));
  EXPECT_EQ(c.Stderr(), kInterrupted);
  EXPECT_TRUE(TemporaryFilesUnder(dir).empty());
  EXPECT_FALSE(fs::exists(out)) << "the folder the run created is left behind";
}

TEST_P(Interrupt, SimulateOverAnEarlierRunLeavesItUnchanged) {
  const int sig = GetParam();
  const TempDir dir("int_sim_over_" + std::to_string(sig));
  const fs::path out = dir / "out";
  ASSERT_EQ(Exec("simulate " + WriteScene(dir, 2.0).string() + " --out " + out.string()).status, 0);
  const std::string traj = Slurp(out / "trajectory.csv"), w = Slurp(out / "w.csv"), summary = Slurp(out / "summary.json");
  Child c({"simulate", WriteScene(dir, 5000.0).string(), "--out", out.string()});
  ASSERT_TRUE(WaitFor([&] { return HasTemporary(out, ".w.") || !c.Running(); }));
  ASSERT_TRUE(c.Running()) << c.Stderr();
  c.Signal(sig);
  EXPECT_EQ(c.ExitCode(), ExpectedCode(sig));
  EXPECT_EQ(c.Stderr(), kInterrupted);
  EXPECT_TRUE(TemporaryFilesUnder(dir).empty());
  EXPECT_TRUE(Slurp(out / "trajectory.csv") == traj);
  EXPECT_TRUE(Slurp(out / "w.csv") == w);
  EXPECT_TRUE(Slurp(out / "summary.json") == summary);
}

TEST_P(Interrupt, RenderKeepsWholeFramesAndNoTemporaries) {
  const int sig = GetParam();
  const TempDir dir("int_render_" + std::to_string(sig));
  const fs::path run = MakeRunFolder(dir, 20.0), out = dir / "render";
  // 4 801 frames per view: far more than are drawn before the signal.
  Child c({"render", run.string(), "--out", out.string(), "--size", "160x90", "--fps", "240"});
  ASSERT_TRUE(WaitFor([&] { return FilesUnder(out, ".png").size() >= 20 || !c.Running(); }));
  ASSERT_TRUE(c.Running()) << c.Stderr();
  c.Signal(sig);
  EXPECT_EQ(c.ExitCode(), ExpectedCode(sig));
  EXPECT_EQ(c.Stderr(), kInterrupted);
  EXPECT_TRUE(TemporaryFilesUnder(dir).empty());
  ExpectEveryPngDecodes(out, 20);
  EXPECT_FALSE(fs::exists(out / "inertial.png")) << "a still of a render that was stopped";
}

// `render --at` with a thousand times and `snapshot --update` with one still
// every 0.025 s stop before their next still; the snapshot leaves no
// baseline behind.
TEST_P(Interrupt, StillsAtTimesStopAndSnapshotWritesNoBaseline) {
  const int sig = GetParam();
  const TempDir dir("int_stills_" + std::to_string(sig));
  const fs::path run = MakeRunFolder(dir, 20.0), out = dir / "stills";
  std::string at;
  for (int k = 0; k < 1000; ++k) at += (k ? "," : "") + std::to_string(k * 0.02);
  Child c({"render", run.string(), "--out", out.string(), "--size", "160x90", "--view", "inertial", "--at", at});
  ASSERT_TRUE(WaitFor([&] { return FilesUnder(out, ".png").size() >= 5 || !c.Running(); }));
  ASSERT_TRUE(c.Running()) << c.Stderr();
  c.Signal(sig);
  EXPECT_EQ(c.ExitCode(), ExpectedCode(sig));
  EXPECT_EQ(c.Stderr(), kInterrupted);
  EXPECT_LT(FilesUnder(out, ".png").size(), 1000u);
  EXPECT_TRUE(TemporaryFilesUnder(dir).empty());
  ExpectEveryPngDecodes(out, 5);

  const fs::path base = dir / "base";
  Child s({"snapshot", run.string(), "--baseline", base.string(), "--update", "--size", "160x90", "--every", "0.025",
           "--out", (dir / "snap").string()});
  ASSERT_TRUE(WaitFor([&] { return FilesUnder(dir / "snap", ".png").size() >= 5 || !s.Running(); }));
  ASSERT_TRUE(s.Running()) << s.Stderr();
  s.Signal(sig);
  EXPECT_EQ(s.ExitCode(), ExpectedCode(sig));
  EXPECT_FALSE(fs::exists(base / "snapshot.json")) << "a baseline from a snapshot that was stopped";
}

// A stand-in for ffmpeg that records its pid and waits, so that the signal
// reliably arrives while the encoder runs.
fs::path FakeFfmpeg(const fs::path& dir) {
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  const fs::path f = bin / "ffmpeg";
  std::ofstream(f) << "#!/bin/sh\necho $$ > \"" << (dir / "ffmpeg.pid").string() << ".tmp\"\nmv \""
                   << (dir / "ffmpeg.pid").string() << ".tmp\" \"" << (dir / "ffmpeg.pid").string()
                   << "\"\nexec sleep 60\n";
  fs::permissions(f, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
  return bin;
}

TEST_P(Interrupt, VideoStopsFfmpegAndRemovesTheUnfinishedVideo) {
  const int sig = GetParam();
  const TempDir dir("int_video_" + std::to_string(sig));
  const fs::path run = MakeRunFolder(dir, 1.0), out = dir / "render";
  const fs::path bin = FakeFfmpeg(dir);
  const char* path = std::getenv("PATH");
  Child c({"render", run.string(), "--out", out.string(), "--size", "160x90", "--view", "inertial", "--no-stills",
           "--video"},
          {"PATH=" + bin.string() + ":" + (path ? path : "/usr/bin:/bin")});
  ASSERT_TRUE(WaitFor([&] { return fs::exists(dir / "ffmpeg.pid") || !c.Running(); }));
  ASSERT_TRUE(c.Running()) << c.Stderr();
  const pid_t ffmpeg = std::stoi(Slurp(dir / "ffmpeg.pid"));
  c.Signal(sig);
  EXPECT_EQ(c.ExitCode(), ExpectedCode(sig));
  EXPECT_EQ(c.Stderr(), kInterrupted);
  // ffmpeg is gone (a process left running would still accept signal 0).
  const bool alive = ::kill(ffmpeg, 0) == 0;
  if (alive) ::kill(ffmpeg, SIGKILL);
  EXPECT_FALSE(alive) << "ffmpeg (pid " << ffmpeg << ") still runs";
  EXPECT_TRUE(TemporaryFilesUnder(dir).empty());
  EXPECT_FALSE(fs::exists(out / "inertial.mp4"));
  ExpectEveryPngDecodes(out / "frames", 31);
}

TEST_P(Interrupt, FiguresKeepWholeFilesAndWriteNoReport) {
  const int sig = GetParam();
  const TempDir dir("int_figures_" + std::to_string(sig));
  const fs::path run = MakeRunFolder(dir, 600.0), out = dir / "figs";
  Child c({"figures", run.string(), "--out", out.string(), "--format", "png"});
  ASSERT_TRUE(WaitFor([&] { return !FilesUnder(out, ".png").empty() || !c.Running(); }));
  ASSERT_TRUE(c.Running()) << c.Stderr();
  c.Signal(sig);
  EXPECT_EQ(c.ExitCode(), ExpectedCode(sig));
  EXPECT_EQ(c.Stderr(), kInterrupted);
  EXPECT_TRUE(TemporaryFilesUnder(dir).empty());
  ExpectEveryPngDecodes(out, 1);
  EXPECT_FALSE(fs::exists(out / "report.md"));
}

TEST_P(Interrupt, RunKeepsTheFinishedRunFolderAndWholeFrames) {
  const int sig = GetParam();
  const TempDir dir("int_run_" + std::to_string(sig));
  const fs::path out = dir / "out";
  Child c({"run", WriteScene(dir, 20.0).string(), "--out", out.string(), "--size", "160x90", "--fps", "240"});
  ASSERT_TRUE(WaitFor([&] { return FilesUnder(out / "frames", ".png").size() >= 10 || !c.Running(); }));
  ASSERT_TRUE(c.Running()) << c.Stderr();
  c.Signal(sig);
  EXPECT_EQ(c.ExitCode(), ExpectedCode(sig));
  EXPECT_EQ(c.Stderr(), kInterrupted);
  EXPECT_TRUE(TemporaryFilesUnder(dir).empty());
  // The simulation had finished: its folder is complete.
  for (const char* f : {"trajectory.csv", "w.csv", "summary.json"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  ExpectEveryPngDecodes(out / "frames", 10);
  EXPECT_FALSE(fs::exists(out / "inertial.mp4"));
}

// The lines of a CSV file, checking that each is whole: it ends with a
// newline and has as many fields as the header.
std::vector<std::string> WholeLines(const fs::path& csv) {
  const std::string text = Slurp(csv);
  EXPECT_TRUE(text.empty() || text.back() == '\n') << csv << " ends in a torn line";
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, (end == std::string::npos ? text.size() : end) - start));
    start = end == std::string::npos ? text.size() : end + 1;
  }
  for (const std::string& l : lines) {
    EXPECT_EQ(std::count(l.begin(), l.end(), ','), std::count(lines[0].begin(), lines[0].end(), ',')) << l;
  }
  return lines;
}

TEST_P(Interrupt, StudyKeepsWholeRowsAndResumesFromThem) {
  const int sig = GetParam();
  const TempDir dir("int_study_" + std::to_string(sig));
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 5.0");
  std::ofstream(dir / "s.toml") << "name = \"int\"\nbase = \"b.toml\"\nsamples = 400\nseed = 5\n[random]\n"
                                   "\"uav.position_m\" = { jitter_normal_m = [5.0, 5.0, 2.0] }\n";
  const fs::path out = dir / "o", shard = out / "shards" / "0-of-1.csv";
  Child c({"study", (dir / "s.toml").string(), "--out", out.string(), "--jobs", "2"});
  ASSERT_TRUE(WaitFor([&] {
    const std::string text = Slurp(shard);
    return std::count(text.begin(), text.end(), '\n') > 5 || !c.Running();
  }));
  ASSERT_TRUE(c.Running()) << c.Stderr();
  c.Signal(sig);
  EXPECT_EQ(c.ExitCode(), ExpectedCode(sig));
  EXPECT_EQ(c.Stderr(), kInterrupted);
  EXPECT_TRUE(TemporaryFilesUnder(dir).empty());
  const size_t rows = WholeLines(shard).size() - 1;
  EXPECT_GE(rows, 5u);
  EXPECT_LT(rows, 400u) << "the study was not stopped";
  EXPECT_FALSE(fs::exists(out / "results.csv"));
  // --resume runs only what is missing and merges all 400.
  const CliResult r = Exec("study " + (dir / "s.toml").string() + " --out " + out.string() + " --jobs 2 --resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(rows) + " already done"), std::string::npos) << r.out;
  std::set<std::string> indices;
  const std::vector<std::string> lines = WholeLines(out / "results.csv");
  for (size_t i = 1; i < lines.size(); ++i) indices.insert(lines[i].substr(0, lines[i].find(',')));
  EXPECT_EQ(lines.size(), 401u);
  EXPECT_EQ(indices.size(), 400u);
}

// Every file under dir (relative path -> bytes), hidden temporaries included.
std::map<std::string, std::string> Contents(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = Slurp(e.path());
  }
  return files;
}

// A merge interrupted while it simulates the kept runs leaves the previous
// merge whole: study.json, the tables and runs/ as they were. The new kept
// runs are made beside the old ones and replace them only when complete.
TEST_P(Interrupt, StudyMergeKeepsThePreviousMerge) {
  const int sig = GetParam();
  const TempDir dir("int_merge_" + std::to_string(sig));
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 400.0");
  std::ofstream(dir / "s.toml") << "name = \"merge\"\nbase = \"b.toml\"\nsamples = 8\nseed = 5\n[random]\n"
                                   "\"uav.position_m\" = { jitter_normal_m = [5.0, 5.0, 2.0] }\n";
  const fs::path out = dir / "o";
  const CliResult first = Exec("study " + (dir / "s.toml").string() + " --out " + out.string() + " --jobs 2 --keep 1");
  ASSERT_EQ(first.status, 0) << first.err;
  const fs::path study = out / "study.json";
  ASSERT_TRUE(fs::exists(study));
  ASSERT_TRUE(fs::is_directory(out / "runs"));
  std::map<std::string, std::string> before;
  for (const char* f : {"study.json", "results.csv", "timings.csv"}) before[f] = Slurp(out / f);
  const auto runs_before = Contents(out / "runs");
  ASSERT_FALSE(runs_before.empty());

  Child c({"study", "merge", out.string(), "--keep", "4"});
  ASSERT_TRUE(c.started());
  // Mid-way through the kept runs: one is streaming its trajectory.
  ASSERT_TRUE(WaitFor([&] {
    for (const fs::path& p : TemporaryFilesUnder(out)) {
      std::error_code ec;
      if (p.filename().string().rfind(".trajectory.", 0) == 0 && fs::file_size(p, ec) > (64u << 10)) return true;
    }
    return !c.Running();
  }));
  ASSERT_TRUE(c.Running()) << "the merge finished before it could be interrupted: " << c.Stderr();
  c.Signal(sig);
  EXPECT_EQ(c.ExitCode(), ExpectedCode(sig));
  EXPECT_EQ(c.Stderr(), kInterrupted);
  EXPECT_TRUE(TemporaryFilesUnder(dir).empty());
  for (const auto& [f, text] : before) EXPECT_EQ(Slurp(out / f), text) << f << " changed";
  EXPECT_EQ(Contents(out / "runs"), runs_before) << "the previous merge's kept runs changed";
  // Merged again to the end, the new kept runs replace the old ones.
  const CliResult again = Exec("study merge " + out.string() + " --keep 4");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_TRUE(TemporaryFilesUnder(dir).empty());
  size_t kept = 0;
  for (const auto& e : fs::directory_iterator(out / "runs")) {
    EXPECT_TRUE(fs::exists(e.path() / "summary.json")) << e.path();
    ++kept;
  }
  EXPECT_EQ(kept, 8u);
}

INSTANTIATE_TEST_SUITE_P(Signals, Interrupt, ::testing::Values(SIGINT, SIGTERM),
                         [](const ::testing::TestParamInfo<int>& i) { return i.param == SIGINT ? "SIGINT" : "SIGTERM"; });

}  // namespace
}  // namespace uavform::test
