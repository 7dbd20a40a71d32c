// `uavform study slurm --submit` and `uavform render --slurm --submit` on a
// real single-node Slurm cluster (label slurm). CTest starts the cluster
// with scripts/slurm-cluster.sh as the fixture slurm_cluster and stops it
// after these tests, pass or fail. Where this machine cannot run a cluster
// (not root, packages missing) the script exits 77 and these tests are
// skipped with its reason; a cluster that should start and does not fails.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "../app/cli_util.hpp"

namespace uavform::test {
namespace {

namespace fs = std::filesystem;

const fs::path kClusterDir = UAVFORM_SLURM_DIR;
constexpr double kJobTimeout_s = 180;

// A shell command's standard output (stderr joined).
std::string Shell(const std::string& cmd) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return "popen failed";
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out;
}

enum class Cluster { kUp, kUnavailable, kBroken };

// Sets SLURM_CONF for this process (uavform and sbatch inherit it).
Cluster FindCluster(std::string& why) {
  if (fs::exists(kClusterDir / "unavailable")) {
    why = "this machine cannot run a Slurm cluster: " + Slurp(kClusterDir / "unavailable");
    return Cluster::kUnavailable;
  }
  if (!fs::exists(kClusterDir / "env")) {
    why = "no cluster in " + kClusterDir.string() + ": `ctest -L slurm` starts one (fixture slurm_cluster), or run "
          "scripts/slurm-cluster.sh start " + kClusterDir.string();
    return Cluster::kUnavailable;
  }
  setenv("SLURM_CONF", (kClusterDir / "slurm.conf").c_str(), 1);
  const std::string state = Shell("sinfo -h -o %t");
  if (state != "idle\n" && state != "mix\n" && state != "alloc\n") {
    why = "the cluster in " + kClusterDir.string() + " started but sinfo says: " + state;
    return Cluster::kBroken;
  }
  return Cluster::kUp;
}

#define REQUIRE_CLUSTER()                                   \
  do {                                                      \
    std::string why;                                        \
    switch (FindCluster(why)) {                             \
      case Cluster::kUp: break;                             \
      case Cluster::kUnavailable: GTEST_SKIP() << why;      \
      case Cluster::kBroken: FAIL() << why;                 \
    }                                                       \
  } while (0)

// The id after `label` in uavform's output ("  array job    12 (4 tasks)").
std::string JobId(const std::string& out, const std::string& label) {
  const size_t at = out.find("  " + label + " job");
  if (at == std::string::npos) return "";
  size_t p = out.find_first_of("0123456789", at);
  const size_t e = out.find_first_not_of("0123456789", p);
  return out.substr(p, e - p);
}

// Waits, at most kJobTimeout_s, until the job has ended; returns its state
// (COMPLETED, FAILED, CANCELLED, ...), or what went wrong.
std::string WaitForJob(const std::string& id) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string last;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < kJobTimeout_s) {
    last = Shell("scontrol show job -o " + id);
    const size_t at = last.find("JobState=");
    if (at != std::string::npos) {
      const std::string state = last.substr(at + 9, last.find(' ', at) - at - 9);
      if (state != "PENDING" && state != "RUNNING" && state != "CONFIGURING" && state != "COMPLETING") return state;
      // A job after a failed one (the cluster also cancels it: kill_invalid_depend).
      if (last.find("Reason=DependencyNeverSatisfied") != std::string::npos) return "PENDING, DependencyNeverSatisfied";
    } else if (last.find("Invalid job id") != std::string::npos) {
      return "GONE (purged before it was seen ending)";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return "still not ended after " + std::to_string(int(kJobTimeout_s)) + " s: " + last;
}

// Every Slurm log of a folder, for failure messages.
std::string Logs(const fs::path& slurm_dir) {
  std::string s;
  if (!fs::is_directory(slurm_dir)) return "(no " + slurm_dir.string() + ")";
  for (const auto& e : fs::directory_iterator(slurm_dir)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".out" || ext == ".err") s += "--- " + e.path().filename().string() + "\n" + Slurp(e.path());
  }
  return s;
}

// Every regular file under dir, but the Slurm folder (relative path -> bytes).
std::map<std::string, std::string> Files(const fs::path& dir) {
  std::map<std::string, std::string> f;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    if (it->path().filename() == "slurm") {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file()) f[fs::relative(it->path(), dir).string()] = Slurp(it->path());
  }
  return f;
}

const std::string kBase = Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 10.0");

TEST(SlurmCluster, StudyOfSixtyFourVariantsInFourTasksMatchesLocalRunsByteForByte) {
  REQUIRE_CLUSTER();
  const TempDir dir("slurm_cluster_study");
  std::ofstream(dir / "b.toml") << kBase;
  std::ofstream(dir / "s.toml") << "name = \"cluster64\"\nbase = \"b.toml\"\nsamples = 16\nseed = 7\n"
                                   "[grid]\n\"limiter.dv_max_mps\" = [2.0, 3.0, 4.0, 5.0]\n[random]\n"
                                   "\"uav.position_m\" = { jitter_normal_m = [5.0, 5.0, 2.0] }\n"
                                   "\"game.weight_scale\" = { log_uniform = [0.05, 0.5] }\n";
  const std::string study = Quote((dir / "s.toml").string());
  // sbatch reads the log names in #SBATCH lines: a space, a quote and '%' must survive.
  const fs::path out = dir / "on the \"cluster\" %j";
  const CliResult r = Exec("study slurm " + study + " --out " + Quote(out.string()) + " --tasks 4 --submit");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const std::string array = JobId(r.out, "array"), merge = JobId(r.out, "merge");
  ASSERT_FALSE(array.empty() || merge.empty()) << r.out;
  // The same study here, while the cluster runs it.
  ASSERT_EQ(Exec("study " + study + " --out " + Quote((dir / "jobs2").string()) + " --jobs 2").status, 0);
  ASSERT_EQ(Exec("study " + study + " --out " + Quote((dir / "jobs1").string()) + " --jobs 1").status, 0);
  const std::string state = WaitForJob(merge);
  ASSERT_EQ(state, "COMPLETED") << Logs(out / "slurm");
  const std::string jobs2 = Slurp(dir / "jobs2" / "results.csv");
  EXPECT_EQ(std::count(jobs2.begin(), jobs2.end(), '\n'), 65);
  EXPECT_TRUE(Slurp(out / "results.csv") == jobs2) << "results.csv from Slurm differs from --jobs 2";
  EXPECT_TRUE(Slurp(dir / "jobs1" / "results.csv") == jobs2) << "--jobs 1 differs from --jobs 2";
  EXPECT_TRUE(fs::exists(out / "study.json"));
  // Four tasks of the array ran, each its own shard, each with its own log.
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(fs::exists(out / "shards" / (std::to_string(k) + "-of-4.csv"))) << k;
    const fs::path log = out / "slurm" / ("array-" + array + "_" + std::to_string(k) + ".out");
    EXPECT_NE(Slurp(log).find("shard " + std::to_string(k) + "/4, 1 thread"), std::string::npos) << log << "\n"
                                                                                                   << Logs(out / "slurm");
  }
  EXPECT_NE(Slurp(out / "slurm" / ("merge-" + merge + ".out")).find("variants     64 (64 ran"), std::string::npos)
      << Logs(out / "slurm");
}

TEST(SlurmCluster, RenderInThreeTasksGivesTheFramesOfALocalRender) {
  REQUIRE_CLUSTER();
  const TempDir dir("slurm_cluster_render");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 3.0");
  ASSERT_EQ(Exec("simulate " + (dir / "b.toml").string() + " --out " + (dir / "run").string()).status, 0);
  const std::string opts = " --size 160x96 --fps 5";  // 16 frames per view
  const fs::path out = dir / "rendered";
  const CliResult r = Exec("render " + (dir / "run").string() + " --out " + out.string() + opts +
                           " --video --slurm --tasks 3 --submit");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const std::string array = JobId(r.out, "array"), final = JobId(r.out, "final");
  ASSERT_FALSE(array.empty() || final.empty()) << r.out;
  ASSERT_EQ(Exec("render " + (dir / "run").string() + " --out " + (dir / "local").string() + opts).status, 0);
  const std::string state = WaitForJob(final);
  ASSERT_EQ(state, "COMPLETED") << Logs(out / "slurm");
  std::map<std::string, std::string> got = Files(out), want = Files(dir / "local");
  EXPECT_EQ(want.size(), 34u);  // 2 x 16 frames, 2 stills
  for (const auto& [name, bytes] : want) {
    ASSERT_TRUE(got.count(name)) << name << "\n" << Logs(out / "slurm");
    EXPECT_TRUE(got[name] == bytes) << name << " differs from the local render's";
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(fs::exists(out / "slurm" / ("render-array-" + array + "_" + std::to_string(k) + ".out"))) << k;
  }
  EXPECT_GT(fs::file_size(out / "inertial.mp4"), 1000u);
  EXPECT_GT(fs::file_size(out / "relative.mp4"), 1000u);
}

}  // namespace
}  // namespace uavform::test
