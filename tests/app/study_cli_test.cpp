// `uavform study` as a user runs it.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_util.hpp"

namespace uavform::test {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) f.push_back(x);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

const std::string kStudy =
    "name = \"cli\"\nbase = \"b.toml\"\nsamples = 4\nseed = 3\n[random]\n"
    "\"uav.position_m\" = { jitter_normal_m = [5.0, 5.0, 2.0] }\n\"game.weight_scale\" = { log_uniform = [0.05, 0.5] }\n";

TEST(CliStudy, ASceneOfAVariantReproducesItsRowBitForBit) {
  const TempDir dir("study_scene");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 10.0");
  std::ofstream(dir / "s.toml") << kStudy;
  const CliResult r = Exec("study " + (dir / "s.toml").string() + " --out " + (dir / "o").string() + " --jobs 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("  variants     4 (4 ran, 4 completed)"), std::string::npos) << r.out;
  const CliResult sc = Exec("study scene " + (dir / "o").string() + " 2 --out " + (dir / "v2.toml").string());
  ASSERT_EQ(sc.status, 0) << sc.err;
  ASSERT_EQ(Exec("simulate " + (dir / "v2.toml").string() + " --out " + (dir / "v2").string()).status, 0);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "v2" / "summary.json"));
  std::ifstream results(dir / "o" / "results.csv");
  std::string header, line;
  std::getline(results, header);
  const std::vector<std::string> cols = Split(header);
  std::vector<std::string> row;
  while (std::getline(results, line)) {
    if (line.rfind("2,", 0) == 0) row = Split(line);
  }
  ASSERT_EQ(row.size(), cols.size());
  auto field = [&](const std::string& c) {
    for (size_t i = 0; i < cols.size(); ++i) {
      if (cols[i] == c) return row[i];
    }
    return std::string("?");
  };
  // The shortest round-trip text of the same double, so equal as numbers.
  EXPECT_EQ(std::stod(field("min_separation_m")), j["min_separation_m"].get<double>());
  EXPECT_EQ(std::stod(field("min_separation_t_s")), j["min_separation_t_s"].get<double>());
  EXPECT_EQ(std::stod(field("input_saturation_fraction")), j["input_saturation_fraction"].get<double>());
  EXPECT_EQ(std::stod(field("pi_iterations_mean")), j["pi_iterations"]["mean"].get<double>());
  EXPECT_EQ(std::stod(field("assignment_cost_m")), j["assignment_cost_m"].get<double>());
  EXPECT_EQ(field("leader"), j["leader"].get<std::string>());
  EXPECT_EQ(field("status"), j["status"].get<std::string>());
}

TEST(CliStudy, ABadStudyExitsTwoWithFileLineKeyAndWritesNothing) {
  const TempDir dir("study_bad");
  std::ofstream(dir / "b.toml") << SceneB();
  std::ofstream(dir / "s.toml") << "name = \"x\"\nbase = \"b.toml\"\n[grid]\n\"limiter.dv_max_mps\" = [0.0]\n";
  const CliResult r = Exec("study " + (dir / "s.toml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: " + (dir / "s.toml").string() +
                       ":4: grid.limiter.dv_max_mps: value 0 makes the base scene invalid: limiter.dv_max_mps: must be in [0.001, 300], got 0\n");
  EXPECT_FALSE(fs::exists(dir / "o"));
  const CliResult shard = Exec("study " + (dir / "s.toml").string() + " --shard 2/2");
  EXPECT_EQ(shard.status, 2);
  EXPECT_EQ(shard.err, "uavform: error: --shard: expected K/N with whole numbers 0 <= K < N, got \"2/2\"\n");
  const CliResult merge = Exec("study merge " + (dir / "nothing").string());
  EXPECT_EQ(merge.status, 2);
  EXPECT_EQ(merge.err, "uavform: error: " + (dir / "nothing").string() +
                           ": not a study folder (no study.resolved.json; run `uavform study` into it first)\n");
}

// An empty --out, and an --out folder that holds no study but has files a
// study would replace (figures/, runs/), are refused, and nothing of the
// folder is touched. Taken as the current folder, '' would lose its figures/
// and runs/.
TEST(CliStudy, AnEmptyOrForeignOutFolderIsRefused) {
  const TempDir dir("study_foreign");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 2.0");
  std::ofstream(dir / "s.toml") << kStudy;
  fs::create_directories(dir / "mine" / "figures");
  std::ofstream(dir / "mine" / "figures" / "paper_fig.txt") << "my figure";
  const std::string study = (dir / "s.toml").string();
  for (const std::string& args : std::vector<std::string>{"study " + study + " --out ''", "study merge ''", "study slurm " + study + " --out ''",
                                  "study scene " + (dir / "mine").string() + " 1 --out ''"}) {
    const CliResult r = Exec(args, dir / "mine");
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("must not be empty"), std::string::npos) << args << ": " << r.err;
  }
  const CliResult r = Exec("study " + study + " --out " + (dir / "mine").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: " + (dir / "mine").string() +
                       ": holds no study (no study.resolved.json) but has figures, which a study would replace: give an "
                       "empty or new folder with --out\n");
  EXPECT_EQ(Slurp(dir / "mine" / "figures" / "paper_fig.txt"), "my figure");
  EXPECT_FALSE(fs::exists(dir / "mine" / "shards"));
}

TEST(CliStudy, MergeOfAnIncompleteStudyNamesTheMissingVariants) {
  const TempDir dir("study_merge");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 2.0");
  std::ofstream(dir / "s.toml") << kStudy;
  ASSERT_EQ(Exec("study " + (dir / "s.toml").string() + " --out " + (dir / "o").string() + " --shard 0/2").status, 0);
  const CliResult m = Exec("study merge " + (dir / "o").string());
  EXPECT_EQ(m.status, 2);
  EXPECT_EQ(m.err, "uavform: error: " + (dir / "o").string() +
                       ": 2 of 4 variants have no result yet: 1, 3 (run the missing shards, or `uavform study ... --resume`)\n");
  ASSERT_EQ(Exec("study " + (dir / "s.toml").string() + " --out " + (dir / "o").string() + " --shard 1/2").status, 0);
  EXPECT_EQ(Exec("study merge " + (dir / "o").string()).status, 0);
  EXPECT_TRUE(fs::exists(dir / "o" / "results.csv"));
  EXPECT_TRUE(fs::exists(dir / "o" / "study.json"));
  // --keep-by chooses the rankings at the merge: 1 of w_final keeps the
  // variant that ended farthest from its slots (read from results.csv).
  ASSERT_EQ(Exec("study merge " + (dir / "o").string() + " --keep 1 --keep-by w_final").status, 0);
  std::istringstream csv(Slurp(dir / "o" / "results.csv"));
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> header;
  for (std::stringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  const size_t w_col = std::find(header.begin(), header.end(), "w_final_max_m2") - header.begin();
  ASSERT_LT(w_col, header.size());
  long farthest = -1;
  double w_max = -1;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    for (std::stringstream row(line); std::getline(row, line, ',');) f.push_back(line);
    if (std::stod(f[w_col]) > w_max) w_max = std::stod(f[w_col]), farthest = std::stol(f[0]);
  }
  const std::string json = Slurp(dir / "o" / "study.json");
  EXPECT_NE(json.find("\"kept\": [\n    " + std::to_string(farthest) + "\n  ]"), std::string::npos) << farthest << " in " << json;
  EXPECT_TRUE(fs::exists(dir / "o" / "runs" / std::to_string(farthest) / "trajectory.csv"));
  // --no-figures: the results again, and no figures or report that would
  // describe the earlier merge.
  ASSERT_TRUE(fs::exists(dir / "o" / "figures"));
  const std::string results = Slurp(dir / "o" / "results.csv");
  const CliResult plain = Exec("study merge " + (dir / "o").string() + " --no-figures");
  EXPECT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(plain.out.find("not drawn (--no-figures); the previous merge's figures and report removed"), std::string::npos) << plain.out;
  EXPECT_FALSE(fs::exists(dir / "o" / "figures"));
  EXPECT_FALSE(fs::exists(dir / "o" / "report.md"));
  EXPECT_FALSE(fs::exists(dir / "o" / "report.html"));
  EXPECT_EQ(Slurp(dir / "o" / "results.csv"), results);
  const CliResult bad = Exec("study merge " + (dir / "o").string() + " --keep-by w_final,speed");
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err, "uavform: error: --keep-by: \"speed\" is not one of t_converged, w_final, min_separation (comma-separated)\n");
}

// Options and STUDY given before a subcommand are refused, naming where
// they belong: CLI11 gives them to `study` itself, so `study --keep 1 merge
// DIR` would merge without --keep, and `study s.toml merge DIR` ignore s.toml.
TEST(CliStudy, OptionsOfStudyBeforeASubcommandAreRefused) {
  const TempDir dir("study_parent_options");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 2.0");
  std::ofstream(dir / "s.toml") << kStudy;
  ASSERT_EQ(Exec("study " + (dir / "s.toml").string() + " --out " + (dir / "o").string() + " --shard 0/1").status, 0);
  const std::string o = (dir / "o").string();
  const std::string before = Slurp(dir / "o" / "study.json");
  const struct {
    std::string args, err;
  } cases[] = {
      {"study --keep 1 merge " + o, "--keep comes before `merge`"},
      {"study " + (dir / "s.toml").string() + " merge " + o, "STUDY comes before `merge`"},
      {"study --jobs 2 scene " + o + " 0", "--jobs comes before `scene`"},
      {"study --out " + o + " slurm " + (dir / "s.toml").string(), "--out comes before `slurm`"},
  };
  for (const auto& c : cases) {
    const CliResult r = Exec(c.args);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_EQ(r.err.rfind("uavform: error: " + c.err + ", where it belongs to `study` itself; give the options of", 0), 0u)
        << c.args << "\n" << r.err;
  }
  EXPECT_EQ(Slurp(dir / "o" / "study.json"), before) << "nothing was merged";
  EXPECT_EQ(Exec("study merge " + o + " --keep 1").status, 0);
}

// A FIFO in place of a study folder's file is refused unread, as bad input
// naming it, by `study merge` and `study --resume`: opened, it would block
// them in open(), deaf to SIGTERM. A FIFO as study.resolved.json is named as
// such, not as a missing file.
TEST(CliStudy, AFifoInAStudyFolderIsRefusedInsteadOfBlocking) {
  const TempDir dir("study_fifo");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 2.0");
  std::ofstream(dir / "s.toml") << kStudy;
  const std::string run = "study " + (dir / "s.toml").string() + " --out " + (dir / "o").string() + " --shard 0/1";
  ASSERT_EQ(Exec(run).status, 0);
  const std::string not_a_file = ": cannot read: it is not a regular file (a FIFO, socket or device)\n";
  struct Case {
    const char* file;
    std::string command;
  };
  for (const Case& c : {Case{"shards/0-of-1.json", "study merge " + (dir / "o").string()},
                        Case{"study.resolved.json", "study merge " + (dir / "o").string()},
                        Case{"shards/0-of-1.timings.csv", run + " --resume"}}) {
    const fs::path kept = dir / "kept";
    fs::copy_file(dir / "o" / c.file, kept, fs::copy_options::overwrite_existing);
    CliResult m;
    {
      FifoThatUnblocks fifo(dir / "o" / c.file);
      ASSERT_TRUE(fifo.ok());
      m = Exec(c.command);
    }
    EXPECT_EQ(m.status, 2) << c.file;
    const std::string err_tail = (dir / "o" / c.file).string() + not_a_file;
    EXPECT_TRUE(m.err.size() >= err_tail.size() && m.err.compare(m.err.size() - err_tail.size(), err_tail.size(), err_tail) == 0)
        << c.file << ": " << m.err;
    fs::remove(dir / "o" / c.file);
    fs::copy_file(kept, dir / "o" / c.file);
  }
}

}  // namespace
}  // namespace uavform::test
