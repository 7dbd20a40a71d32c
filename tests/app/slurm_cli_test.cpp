// `uavform study slurm` and `uavform render --slurm` without a cluster: the
// scripts they write are run here with bash, as Slurm would run them (one
// process per array task with SLURM_ARRAY_TASK_ID set, then the final job),
// from another folder, and must give the bytes of a local run. The same
// scripts on a real cluster: tests/slurm/slurm_cluster_test.cpp.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_util.hpp"

namespace uavform::test {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> SbatchLines(const fs::path& script) {
  std::vector<std::string> lines;
  std::istringstream in(Slurp(script));
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("#SBATCH ", 0) == 0) lines.push_back(line.substr(8));
  }
  return lines;
}

const std::string kStudy =
    "name = \"slurm_cli\"\nbase = \"b.toml\"\nsamples = 3\nseed = 11\n[grid]\n\"limiter.dv_max_mps\" = [2.0, 4.0]\n"
    "[random]\n\"uav.position_m\" = { jitter_normal_m = [5.0, 5.0, 2.0] }\n";

fs::path WriteStudy(const fs::path& dir) {
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 6.0");
  std::ofstream(dir / "s.toml") << kStudy;
  return dir / "s.toml";
}

TEST(CliSlurm, StudyScriptsRunByBashGiveTheLocalResultsByteForByte) {
  const TempDir dir("slurm_study");
  const fs::path study = WriteStudy(dir);
  // A folder name with a space, quotes, a '%' and a '$': the scripts must carry it intact.
  const fs::path out = dir / "st u'd\"y %A $HOME";
  const CliResult r = Exec("study slurm " + Quote(study.string()) + " --out " + Quote(out.string()) +
                           " --tasks 4 --sbatch-arg=--time=00:05:00");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("6 variants in 4 tasks"), std::string::npos) << r.out;
  const fs::path array = out / "slurm" / "array.sbatch", merge = out / "slurm" / "merge.sbatch";
  ASSERT_TRUE(fs::exists(array) && fs::exists(merge)) << r.out;
  // Nothing runs before Slurm runs it: no results, no shards.
  EXPECT_FALSE(fs::exists(out / "results.csv"));
  EXPECT_FALSE(fs::exists(out / "shards"));
  const std::vector<std::string> a = SbatchLines(array);
  ASSERT_GE(a.size(), 3u);
  EXPECT_EQ(a[0], "--job-name=uavform-slurm_cli");
  EXPECT_EQ(a[1], "--array=0-3");
  EXPECT_EQ(a.back(), "--time=00:05:00");
  EXPECT_EQ(SbatchLines(merge).back(), "--time=00:05:00");
  const fs::path log = dir / "log.txt";
  for (int k = 0; k < 4; ++k) {
    ASSERT_EQ(RunScript(array, "SLURM_ARRAY_TASK_ID=" + std::to_string(k), log), 0) << Slurp(log);
    EXPECT_TRUE(fs::exists(out / "shards" / (std::to_string(k) + "-of-4.csv"))) << Slurp(log);
  }
  EXPECT_FALSE(fs::exists(out / "results.csv"));  // only the merge writes it
  ASSERT_EQ(RunScript(merge, "", log), 0) << Slurp(log);
  const CliResult local = Exec("study " + Quote(study.string()) + " --out " + Quote((dir / "local").string()) + " --jobs 2");
  ASSERT_EQ(local.status, 0) << local.err;
  const std::string expected = Slurp(dir / "local" / "results.csv");
  EXPECT_EQ(std::count(expected.begin(), expected.end(), '\n'), 7);  // header and 6 variants
  EXPECT_EQ(Slurp(out / "results.csv"), expected);
  EXPECT_TRUE(fs::exists(out / "study.json"));
  // A task run again (requeued) skips what it finished and leaves the shard as it was.
  const std::string shard = Slurp(out / "shards" / "1-of-4.csv");
  ASSERT_EQ(RunScript(array, "SLURM_ARRAY_TASK_ID=1", log), 0) << Slurp(log);
  EXPECT_NE(Slurp(log).find("0 variants in"), std::string::npos) << Slurp(log);
  EXPECT_EQ(Slurp(out / "shards" / "1-of-4.csv"), shard);
  EXPECT_TRUE(fs::exists(out / "figures"));
  // --no-figures: the merge script merges without them, as `study --no-figures` does.
  const fs::path plain = dir / "plain";
  ASSERT_EQ(Exec("study slurm " + Quote(study.string()) + " --out " + Quote(plain.string()) + " --tasks 2 --no-figures").status, 0);
  for (int k = 0; k < 2; ++k) ASSERT_EQ(RunScript(plain / "slurm" / "array.sbatch", "SLURM_ARRAY_TASK_ID=" + std::to_string(k), log), 0);
  ASSERT_EQ(RunScript(plain / "slurm" / "merge.sbatch", "", log), 0) << Slurp(log);
  EXPECT_NE(Slurp(log).find("not drawn (--no-figures)"), std::string::npos) << Slurp(log);
  EXPECT_EQ(Slurp(plain / "results.csv"), expected);
  EXPECT_FALSE(fs::exists(plain / "figures"));
  const CliResult one = Exec("study " + Quote(study.string()) + " --out " + Quote((dir / "one").string()) + " --no-figures");
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_EQ(Slurp(dir / "one" / "results.csv"), expected);
  EXPECT_FALSE(fs::exists(dir / "one" / "figures"));
  EXPECT_FALSE(fs::exists(dir / "one" / "report.md"));
}

TEST(CliSlurm, ABadStudyExitsTwoLikeStudyAndWritesNothing) {
  const TempDir dir("slurm_bad");
  std::ofstream(dir / "b.toml") << SceneB();
  std::ofstream(dir / "s.toml") << "name = \"x\"\nbase = \"b.toml\"\n[grid]\n\"limiter.dv_max_mps\" = [0.0]\n";
  const std::string s = (dir / "s.toml").string(), o = (dir / "o").string();
  const CliResult plain = Exec("study " + s + " --out " + o);
  const CliResult slurm = Exec("study slurm " + s + " --out " + o + " --submit");
  EXPECT_EQ(slurm.status, 2);
  EXPECT_EQ(slurm.err, plain.err);
  EXPECT_EQ(slurm.err, "uavform: error: " + s +
                           ":4: grid.limiter.dv_max_mps: value 0 makes the base scene invalid: limiter.dv_max_mps: must be "
                           "in [0.001, 300], got 0\n");
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST(CliSlurm, BadSlurmOptionsExitTwoWithOneLineAndWriteNothing) {
  const TempDir dir("slurm_opts");
  const std::string study = WriteStudy(dir).string(), out = " --out " + (dir / "o").string();
  struct Case {
    std::string args, err;
  } cases[] = {
      {"--tasks 7", "uavform: error: --tasks: 7 tasks for 6 variants: give at most 6\n"},
      {"--sbatch-arg=time=1", "uavform: error: --sbatch-arg: expected an sbatch option such as --time=02:00:00 or "
                              "--partition=long, got \"time=1\"\n"},
      {"--tasks 0", ""},  // CLI11's own words
  };
  for (const Case& c : cases) {
    const CliResult r = Exec("study slurm " + study + out + " " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    if (!c.err.empty()) {
      EXPECT_EQ(r.err, c.err) << c.args;
    }
    EXPECT_FALSE(fs::exists(dir / "o")) << c.args;
  }
  // A newline inside the argument ($'...' is bash's, not /bin/sh's).
  const std::string cmd = "bash -c " + Quote(Exe() + " study slurm " + study + out + " --sbatch-arg=$'--time=1\\nrm -rf x'") +
                          " 2> " + Quote((dir / "err.txt").string());
  const int raw = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(raw), 2);
  EXPECT_EQ(Slurp(dir / "err.txt"),
            "uavform: error: --sbatch-arg: \"--time=1; rm -rf x\" holds a newline or another control character; give one "
            "sbatch option per --sbatch-arg\n");
  EXPECT_FALSE(fs::exists(dir / "o"));
}

// --sbatch-arg takes one value each time, so in `--sbatch-arg --mem=1G STUDY`
// STUDY is the study file, not a second value.
TEST(CliSlurm, SbatchArgBeforeTheStudyFileTakesOneValue) {
  const TempDir dir("slurm_argorder");
  const std::string study = WriteStudy(dir).string();
  const CliResult r =
      Exec("study slurm --sbatch-arg=--time=1 --sbatch-arg --mem=1G " + study + " --out " + (dir / "o").string() + " --tasks 2");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = SbatchLines(dir / "o" / "slurm" / "array.sbatch");
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(lines[lines.size() - 2], "--time=1");
  EXPECT_EQ(lines.back(), "--mem=1G");
}

TEST(CliSlurm, SubmitWithoutSbatchIsOneLineExitOneAndWritesNothing) {
  const TempDir dir("slurm_nosbatch");
  const std::string study = WriteStudy(dir).string();
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", "/nonexistent", 1);  // /bin/sh and uavform are started by their full paths
  const CliResult r = Exec("study slurm " + study + " --out " + (dir / "o").string() + " --submit");
  setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "uavform: error: --submit needs sbatch, which is not on PATH (Slurm's client; Debian package slurm-client)\n");
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST(CliSlurm, AFolderOfAnotherStudyIsRefused) {
  const TempDir dir("slurm_other");
  const std::string study = WriteStudy(dir).string(), o = (dir / "o").string();
  ASSERT_EQ(Exec("study " + study + " --out " + o + " --shard 0/6").status, 0);
  std::ofstream(dir / "t.toml") << Replace(kStudy, "seed = 11", "seed = 12");
  const CliResult r = Exec("study slurm " + (dir / "t.toml").string() + " --out " + o);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(o + ": holds another study (slurm_cli, hash "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o" / "slurm"));
}

TEST(CliSlurm, RenderSlurmOptionsAreCheckedBeforeAnythingIsSimulated) {
  const TempDir dir("slurm_render_opts");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 2.0");
  const std::string scene = (dir / "b.toml").string(), out = " --out " + (dir / "o").string();
  struct Case {
    std::string args, err;
  } cases[] = {
      {"--tasks 3", "uavform: error: --tasks, --sbatch-arg and --submit go with --slurm\n"},
      {"--submit", "uavform: error: --tasks, --sbatch-arg and --submit go with --slurm\n"},
      {"--slurm --shard 0/2", "uavform: error: --slurm makes its own shards (--tasks N): drop --shard\n"},
      {"--slurm --sbatch-arg=x", "uavform: error: --sbatch-arg: expected an sbatch option such as --time=02:00:00 or "
                                 "--partition=long, got \"x\"\n"},
  };
  for (const Case& c : cases) {
    const CliResult r = Exec("render " + scene + out + " " + c.args);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_EQ(r.err, c.err) << c.args;
    EXPECT_FALSE(fs::exists(dir / "o")) << c.args;
  }
  // Found once the run's length is known: after the simulation, before any script.
  const CliResult many = Exec("render " + scene + out + " --fps 5 --slurm --tasks 12");
  EXPECT_EQ(many.status, 2);
  EXPECT_EQ(many.err, "uavform: error: --tasks: 12 tasks for 11 frames: give at most 11\n");
  EXPECT_FALSE(fs::exists(dir / "o" / "slurm"));
  const CliResult video = Exec("render " + scene + out + " --fps 5 --slurm --frames 2:5 --video");
  EXPECT_EQ(video.status, 2);
  EXPECT_EQ(video.err, "uavform: error: --video needs every frame: drop --frames A:B (or make it 0:) and --shard\n");
  EXPECT_FALSE(fs::exists(dir / "o" / "slurm"));
}

}  // namespace
}  // namespace uavform::test
