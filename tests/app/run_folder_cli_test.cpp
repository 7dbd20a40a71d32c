// The run folder as the command line writes it: the properties that show
// only in the real binary.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_util.hpp"

namespace uavform::test {
namespace {

namespace fs = std::filesystem;

std::string LastLine(const fs::path& p) {
  std::ifstream in(p);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// `figures SCENE` of a simulation that ends in envelope_exit exits 3
// (README), with the figures of what was simulated. `render SCENE` is
// checked in the gl tests.
TEST(CliRunFolder, FiguresOfARunThatStoppedEarlyExitsThree) {
  const TempDir dir("stopped");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 5.0\nv_min_mps = 30.0");
  const CliResult r = Exec("figures " + (dir / "b.toml").string() + " --out " + (dir / "o").string() + " --format png");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("simulation stopped early: UAV "), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "o" / "figures" / "fig03_w.png"));  // the figures of what was simulated
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "o" / "summary.json"));
  EXPECT_EQ(j["status"], "envelope_exit");
}

// A scene file name that is not UTF-8 is written into summary.json escaped,
// and the folder is the new run's, every file. A failed write (JSON refusing
// the file name's bytes) must not leave new CSVs beside an old summary.json:
// the folder would look complete.
TEST(CliRunFolder, ANonUtf8SceneFileNameGivesAWholeRunFolder) {
  const TempDir dir("utf8");
  const fs::path o = dir / "o";
  std::ofstream(dir / "b.toml") << SceneB();
  ASSERT_EQ(Exec("simulate " + (dir / "b.toml").string() + " --out " + o.string()).status, 0);
  const std::string bad_name = "bad\xff.toml";
  std::ofstream(dir / bad_name) << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 3.0");
  const CliResult r = Exec("simulate '" + (dir / bad_name).string() + "' --out " + o.string());
  EXPECT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(o / "summary.json"));
  EXPECT_EQ(j["scene_source"], (dir / "bad\\xff.toml").string());
  EXPECT_DOUBLE_EQ(j["t_stop_s"].get<double>(), 3.0);
  // Every file of the folder is of the same (second) run.
  EXPECT_EQ(LastLine(o / "trajectory.csv").rfind("3,c,", 0), 0u) << LastLine(o / "trajectory.csv");
  EXPECT_EQ(LastLine(o / "w.csv").rfind("3,", 0), 0u) << LastLine(o / "w.csv");
}

// Samples are streamed to disk, so memory does not grow with the run: held
// in memory, 1e5 s of scene B would take 8 GB, and output_rate_hz = 1e4
// would not fit.
TEST(CliRunFolder, MemoryStaysFixedWhateverTheRunLength) {
  const TempDir dir("memory");
  // 100 s at 1 kHz: 300 000 trajectory rows, about 90 MB of CSV.
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 100.0\noutput_rate_hz = 1000.0");
  std::ofstream(dir / "short.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 0.1\noutput_rate_hz = 1000.0");
  const auto [status, peak_bytes] = ExecMeasuringMemory({"simulate", (dir / "b.toml").string(), "--out", (dir / "o").string()});
  const auto [short_status, base_bytes] =
      ExecMeasuringMemory({"simulate", (dir / "short.toml").string(), "--out", (dir / "s").string()});
  EXPECT_EQ(status, 0);
  EXPECT_EQ(short_status, 0);
  const auto csv_bytes = static_cast<long>(fs::file_size(dir / "o" / "trajectory.csv"));
  RecordProperty("peak_rss_MB", std::to_string(peak_bytes / 1e6));
  RecordProperty("peak_rss_of_a_0.1_s_run_MB", std::to_string(base_bytes / 1e6));
  RecordProperty("trajectory_MB", std::to_string(csv_bytes / 1e6));
  EXPECT_GT(csv_bytes, 60'000'000L);
  // What the run adds to the process is a fixed buffer, not the run: the
  // 1000x longer run needs at most a few MB more than the 0.1 s one.
  EXPECT_LT(peak_bytes - base_bytes, 8'000'000L)
      << "peak " << peak_bytes / 1e6 << " MB against " << base_bytes / 1e6 << " MB for a 0.1 s run; " << csv_bytes / 1e6
      << " MB of CSV";
}

// Four simulates into one --out at once leave the files of one run: commits
// take the folder's lock in turn. Without it a folder can look complete
// (summary.json present, every exit status 0) with one run's trajectory.csv
// and another's w.csv and summary.json (6 in 60 rounds).
TEST(CliRunFolder, ConcurrentRunsIntoOneFolderLeaveTheFilesOfOneRun) {
  const TempDir dir("concurrent");
  constexpr int kVariants = 4;
  std::vector<std::string> traj(kVariants), w(kVariants);
  for (int v = 0; v < kVariants; ++v) {
    // Variants that differ in one start altitude, and in name.
    std::string scene = Replace(SceneB(), "name = \"rot_0\"", "name = \"v" + std::to_string(v) + "\"");
    scene = Replace(scene, "t_end_s = 20.0", "t_end_s = 4.0");
    scene = Replace(scene, "position_m = [0.0, 0.0, 500.0]", "position_m = [0.0, 0.0, 50" + std::to_string(v) + ".0]");
    std::ofstream(dir / ("v" + std::to_string(v) + ".toml")) << scene;
    const fs::path ref = dir / ("ref" + std::to_string(v));
    ASSERT_EQ(Exec("simulate " + (dir / ("v" + std::to_string(v) + ".toml")).string() + " --out " + ref.string()).status, 0);
    traj[v] = Slurp(ref / "trajectory.csv");
    w[v] = Slurp(ref / "w.csv");
  }
  const fs::path shared = dir / "shared";
  const std::string cmd = "for v in 0 1 2 3; do " + Quote(Exe()) + " simulate " + Quote(dir.string()) + "/v$v.toml --out " +
                          Quote(shared.string()) + " > /dev/null 2>&1 & done; wait";
  for (int round = 0; round < 25; ++round) {
    ASSERT_EQ(std::system(("bash -c " + Quote(cmd)).c_str()), 0);
    const std::string t = Slurp(shared / "trajectory.csv");
    int v = 0;
    while (v < kVariants && traj[v] != t) ++v;
    ASSERT_LT(v, kVariants) << "round " << round << ": trajectory.csv is none of the runs'";
    EXPECT_EQ(Slurp(shared / "w.csv"), w[v]) << "round " << round << ": w.csv is not the run of trajectory.csv (v" << v << ")";
    const auto summary = nlohmann::json::parse(Slurp(shared / "summary.json"));
    EXPECT_EQ(summary.value("scene", ""), "v" + std::to_string(v)) << "round " << round << ": summary.json is another run's";
    if (HasFailure()) break;
  }
}

}  // namespace
}  // namespace uavform::test
