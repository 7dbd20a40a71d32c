// figures/report.*: regression tests for the report defects found in review (issue 13).

#include "figures/report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "figures/figures_job.hpp"
#include "run/run_data.hpp"
#include "sim/run_output.hpp"
#include "sim/scene_file.hpp"
#include "../test_files.hpp"

namespace uavform::figures {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::Slurp;
using ::uavform::test::FreshDir;

Scenario Paper(double t_end_s) {
  Scenario s = LoadSceneFile(std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml");
  s.t_end_s = t_end_s;
  return s;
}

std::map<std::string, ReportRow> Rows(const fs::path& dir) {
  std::map<std::string, ReportRow> by;
  for (const auto& r : CompareWithPaper(run::LoadRunFolder(dir))) by[r.quantity] = r;
  return by;
}

// Issue 13 item 11: with converged_w_m2 = 0.25 the row "time to max w ≤ 1 m²"
// showed the time to 0.25 m² beside the paper's time to 1 m².
TEST(Report, MislabelsTheConvergenceThresholdRegression) {
  const fs::path dir = FreshDir("threshold");
  Scenario s = Paper(42.0);
  s.converged_w_m2 = 0.25;
  const SimulationResult r = SimulateToFolder(dir, s);
  ASSERT_TRUE(r.t_converged_s && r.t_converged_1m2_s);
  ASSERT_GT(*r.t_converged_s, *r.t_converged_1m2_s);  // 0.25 m² is reached later
  char buf[64];
  const auto by = Rows(dir);
  std::snprintf(buf, sizeof buf, "%.2f", *r.t_converged_1m2_s);
  EXPECT_EQ(by.at("time to max w ≤ 1 m² (s)").run, buf);
  EXPECT_EQ(by.at("time to max w ≤ 1 m² (s)").paper, "33.54");
  std::snprintf(buf, sizeof buf, "%.2f", *r.t_converged_s);
  EXPECT_EQ(by.at("time to max w ≤ 0.25 m² (s), this scene's ς2").run, buf);
  EXPECT_EQ(by.at("time to max w ≤ 0.25 m² (s), this scene's ς2").paper, "not printed");
  fs::remove_all(dir);
}

// Issue 13 item 12: the separation figure paired samples by index, so UAVs on
// different time grids gave wrong times (s1 thinned to 25 Hz: 16.96 s for
// the true 8.48 s). Such a run folder is now refused with its line.
TEST(Report, SeparationPairsSamplesByIndexRegression) {
  const fs::path dir = FreshDir("thinned");
  SimulateToFolder(dir, Paper(2.0));
  std::ifstream in(dir / "trajectory.csv");
  std::string line, kept;
  std::getline(in, line);
  kept = line + "\n";
  int s1_rows = 0, line_no = 1, first_missing_line = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find(",s1,") != std::string::npos && s1_rows++ % 2 == 1) {
      if (!first_missing_line) first_missing_line = line_no;
      continue;
    }
    kept += line + "\n";
  }
  in.close();
  std::ofstream(dir / "trajectory.csv") << kept;
  try {
    run::LoadRunFolder(dir);
    FAIL() << "a trajectory with s1 on a 25 Hz grid was accepted";
  } catch (const run::RunFolderError& e) {
    // The second time block (t = 0.02 s) lacks s1; the error is found where t = 0.04 s begins.
    EXPECT_EQ(std::string(e.what()), (dir / "trajectory.csv").string() + ":15: uav: UAV s1 has no row at t = 0.02 s (rows from "
                                     "line 9; every time needs one row for every UAV)");
  }
  fs::remove_all(dir);
}

// Issue 13 item 13: "Reproduce" printed `uavform run <scene>` without the
// options, and `uavform run ` with a trailing blank for the built-in scene.
TEST(Report, ReproduceCommandDoesNotReproduceTheRunRegression) {
  const fs::path dir = FreshDir("reproduce");
  SimulateToFolder(dir, Paper(1.0), {}, {"/opt/bin/uavform", "run", "scenes/x.toml", "--out", "my run", "--size", "640x360", "--trail", "it's"});
  FiguresJob job;
  job.run_dir = job.out_dir = dir;
  job.formats = {Format::kSvg};
  RunFiguresJob(job);
  const std::string md = Slurp(dir / "report.md");
  EXPECT_NE(md.find("```sh\nuavform run scenes/x.toml --out 'my run' --size 640x360 --trail 'it'\\''s'\n```"), std::string::npos) << md;
  // Without a recorded command (older runs, other programs): the scene, or nothing for the built-in one.
  nlohmann::json j = nlohmann::json::parse(Slurp(dir / "summary.json"));
  j.erase("command");
  j["scene_source"] = "paper_hexagon.toml (built-in)";
  std::ofstream(dir / "summary.json") << j.dump();
  RunFiguresJob(job);
  EXPECT_NE(Slurp(dir / "report.md").find("```sh\nuavform run\n```"), std::string::npos);
  fs::remove_all(dir);
}

// Issue 13 items 14 and 15: stills went missing when figures --out was not
// the run folder, and the videos were never shown.
TEST(Report, StillsAndVideosAreFoundInTheRunFolderRegression) {
  const fs::path root = FreshDir("stills");
  const fs::path run_dir = root / "run", out = root / "elsewhere";
  SimulateToFolder(run_dir, Paper(1.0));
  for (const char* f : {"inertial.png", "relative.png", "inertial.mp4", "relative.mp4"}) std::ofstream(run_dir / f) << "x";
  FiguresJob job;
  job.run_dir = run_dir;
  job.out_dir = out;
  job.formats = {Format::kSvg};
  RunFiguresJob(job);
  const std::string md = Slurp(out / "report.md"), html = Slurp(out / "report.html");
  EXPECT_NE(md.find("![../run/inertial.png](../run/inertial.png)"), std::string::npos) << md;
  EXPECT_NE(md.find("- [../run/relative.mp4](../run/relative.mp4)"), std::string::npos) << md;
  EXPECT_NE(html.find("<img src=\"../run/relative.png\""), std::string::npos) << html;
  EXPECT_NE(html.find("<video controls preload=metadata width=960 src=\"../run/inertial.mp4\"></video>"), std::string::npos) << html;
  fs::remove_all(root);
}

// figures on a run folder whose summary.json lacks keys said
// "[json.exception.type_error.302] type must be number, but is number" (exit
// 1), and refused a folder without summary.json although it is optional.
TEST(Report, ARunFolderWithoutSummaryKeysGetsAReportRegression) {
  const fs::path dir = FreshDir("nokeys");
  SimulateToFolder(dir, Paper(1.0));
  FiguresJob job;
  job.run_dir = job.out_dir = dir;
  job.formats = {Format::kSvg};
  for (const char* summary : std::vector<const char*>{"{}", nullptr}) {
    if (summary) {
      std::ofstream(dir / "summary.json") << summary;
    } else {
      fs::remove(dir / "summary.json");
    }
    EXPECT_NO_THROW(RunFiguresJob(job)) << (summary ? summary : "no summary.json");
    const auto by = Rows(dir);
    EXPECT_EQ(by.at("leader").run, "not recorded");
    EXPECT_EQ(by.at("w(0) (m²)").run, "not recorded");
    EXPECT_EQ(by.at("trim α (deg), T (N)").run, "not recorded");
    EXPECT_NE(Slurp(dir / "report.md").find("| assignment cost (m) | not printed (147.36 for its mapping) | not recorded | – |"),
              std::string::npos);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uavform::figures
