// `uavform render --slurm` without a cluster (label gl): its scripts, run
// with bash as Slurm would run them, give the frames and stills of a local
// render byte for byte; a task run again keeps what it finished.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_util.hpp"

namespace uavform::test {
namespace {

namespace fs = std::filesystem;

// Every file under dir (relative path -> bytes).
std::map<std::string, std::string> Files(const fs::path& dir) {
  std::map<std::string, std::string> f;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) f[fs::relative(e.path(), dir).string()] = Slurp(e.path());
  }
  return f;
}

TEST(CliRenderSlurm, ScriptsRunByBashGiveTheFramesAndStillsOfALocalRender) {
  const TempDir dir("render_slurm");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 2.0");
  ASSERT_EQ(Exec("simulate " + (dir / "b.toml").string() + " --out " + (dir / "run").string()).status, 0);
  const std::string opts = " --size 160x96 --fps 5 --mesh-forward=+x --camera top";  // 11 frames per view
  const fs::path out = dir / "o ut";  // a space, which the scripts must carry intact
  const CliResult r = Exec("render " + (dir / "run").string() + " --out " + Quote(out.string()) + opts +
                           " --video --slurm --tasks 3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("11 frames of 2 view(s) in 3 tasks"), std::string::npos) << r.out;
  const fs::path array = out / "slurm" / "render-array.sbatch", final = out / "slurm" / "render-final.sbatch";
  ASSERT_TRUE(fs::exists(array) && fs::exists(final));
  EXPECT_FALSE(fs::exists(out / "frames"));  // nothing rendered before Slurm runs it
  EXPECT_NE(Slurp(array).find("'--camera=top'"), std::string::npos) << Slurp(array);
  const fs::path log = dir / "log.txt";
  for (int k = 0; k < 3; ++k) ASSERT_EQ(RunScript(array, "SLURM_ARRAY_TASK_ID=" + std::to_string(k), log), 0) << Slurp(log);
  EXPECT_FALSE(fs::exists(out / "inertial.png"));  // the stills are the final job's
  // A task run again (requeued) finds its frames and renders none.
  ASSERT_EQ(RunScript(array, "SLURM_ARRAY_TASK_ID=1", log), 0) << Slurp(log);
  EXPECT_NE(Slurp(log).find("render       0 frames"), std::string::npos) << Slurp(log);
  EXPECT_NE(Slurp(log).find("resume       8 frames were there already"), std::string::npos) << Slurp(log);
  ASSERT_EQ(RunScript(final, "", log), 0) << Slurp(log);
  EXPECT_NE(Slurp(log).find("resume       22 frames were there already"), std::string::npos) << Slurp(log);

  const CliResult local = Exec("render " + (dir / "run").string() + " --out " + (dir / "local").string() + opts);
  ASSERT_EQ(local.status, 0) << local.err;
  std::map<std::string, std::string> got = Files(out), want = Files(dir / "local");
  EXPECT_EQ(want.size(), 24u);  // 22 frames, 2 stills
  for (const auto& [name, bytes] : want) {
    ASSERT_TRUE(got.count(name)) << name;
    EXPECT_TRUE(got[name] == bytes) << name << " differs from the local render's";
  }
  EXPECT_GT(fs::file_size(out / "inertial.mp4"), 1000u);
  EXPECT_GT(fs::file_size(out / "relative.mp4"), 1000u);
}

}  // namespace
}  // namespace uavform::test
