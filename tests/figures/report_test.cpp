// figures/report.*: what the run report says against what the run folder holds.

#include "figures/report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "figures/figure_data.hpp"
#include "figures/figures_job.hpp"
#include "run/run_data.hpp"
#include "sim/run_output.hpp"
#include "sim/scene_file.hpp"
#include "../test_files.hpp"

namespace uavform::figures {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::Slurp;
using ::uavform::test::TempDir;

Scenario Paper(double t_end_s) {
  Scenario s = LoadSceneFile(std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml");
  s.t_end_s = t_end_s;
  return s;
}

// The figures job that writes dir's figures and report into dir.
FiguresJob JobIn(const fs::path& dir, std::vector<Format> formats) {
  FiguresJob job;
  job.run_dir = job.out_dir = dir;
  job.formats = std::move(formats);
  return job;
}

std::map<std::string, ReportRow> Rows(const fs::path& dir) {
  std::map<std::string, ReportRow> by;
  for (const auto& r : CompareWithPaper(run::LoadRunFolder(dir))) by[r.quantity] = r;
  return by;
}

// With converged_w_m2 = 0.25 the convergence row names 0.25 m², the
// threshold its time is for, not the paper's 1 m².
TEST(Report, LabelsTheConvergenceThresholdItsTimeIsFor) {
  const TempDir dir("threshold");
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
}

// Pairing samples by index would give UAVs on different time grids wrong
// times (s1 thinned to 25 Hz: 16.96 s for the true 8.48 s): such a run
// folder is refused with its line.
TEST(Report, ARunFolderWithUavsOnDifferentTimesIsRefused) {
  const TempDir dir("thinned");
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
}

// "Reproduce" gives the command with its options, and `uavform run` without
// a trailing blank for the built-in scene.
TEST(Report, TheReproduceCommandReproducesTheRun) {
  const TempDir dir("reproduce");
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
}

// The stills and videos are found in the run folder when figures --out is
// elsewhere, and shown.
TEST(Report, StillsAndVideosAreFoundInTheRunFolder) {
  const TempDir root("stills");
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
  // Each video's still is its poster: a printed or screenshotted report shows the flight.
  EXPECT_NE(html.find("<video controls preload=metadata width=960 poster=\"../run/inertial.png\" src=\"../run/inertial.mp4\">"
                      "</video>"),
            std::string::npos)
      << html;
  EXPECT_NE(html.find("poster=\"../run/relative.png\" src=\"../run/relative.mp4\""), std::string::npos) << html;
}

// figures --format pdf: the report links every PDF (a PDF cannot be an <img>);
// with PNGs drawn too it shows the PNGs.
TEST(Report, PdfFiguresAreLinkedFromTheReport) {
  const TempDir dir("pdf");
  SimulateToFolder(dir, Paper(1.0));
  FiguresJob job = JobIn(dir, {Format::kPdf});
  RunFiguresJob(job);
  const std::string md = Slurp(dir / "report.md"), html = Slurp(dir / "report.html");
  EXPECT_NE(md.find("- [figures/fig03_w.pdf](figures/fig03_w.pdf)"), std::string::npos) << md;
  EXPECT_NE(html.find("<a href=\"figures/fig03_w.pdf\">figures/fig03_w.pdf</a>"), std::string::npos) << html;
  EXPECT_EQ(html.find("<img src=\"figures/fig03_w.pdf\""), std::string::npos);
  job.formats = {Format::kPdf, Format::kPng};
  RunFiguresJob(job);
  EXPECT_NE(Slurp(dir / "report.html").find("<img src=\"figures/fig03_w.png\""), std::string::npos);
}

// A summary.json without some keys, or none at all (it is optional), still
// gets a report, not a JSON type error.
TEST(Report, ARunFolderWithoutSummaryKeysGetsAReport) {
  const TempDir dir("nokeys");
  SimulateToFolder(dir, Paper(1.0));
  const FiguresJob job = JobIn(dir, {Format::kSvg});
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
    // Nothing recorded is not "nothing differs".
    EXPECT_NE(Slurp(dir / "report.md").find("Not recorded: this run folder's summary.json holds no settings to compare."),
              std::string::npos);
    EXPECT_EQ(Slurp(dir / "report.md").find("None of the compared settings differ."), std::string::npos);
  }
}

// The paper's scene with TOML tables appended (the newer settings), flown
// for t_end_s into dir/run; returns its run folder.
fs::path SimulatePaperWith(const fs::path& dir, const std::string& tables, double t_end_s) {
  const std::string paper = std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml";
  std::ofstream(dir / "scene.toml") << Slurp(paper) << "\n" << tables;
  Scenario s = LoadSceneFile(dir / "scene.toml");
  s.t_end_s = t_end_s;
  SimulateToFolder(dir / "run", s);
  return dir / "run";
}

std::string ReportOf(const fs::path& run_dir) {
  RunFiguresJob(JobIn(run_dir, {Format::kSvg}));
  return Slurp(run_dir / "report.md");
}

TEST(Report, ABaselineRunIsNotComparedWithThePaperAsTheGame) {
  const TempDir dir("baseline");
  const fs::path run_dir = SimulatePaperWith(dir, "[controller]\nkind = \"pd_slot\"\n", 4.0);
  const std::string md = ReportOf(run_dir);
  // The controller (gain_per_s defaults to 0.2 1/s) among the settings that differ.
  EXPECT_NE(md.find("| controller | the game (sng) | pd_slot, k = 0.2 1/s |"), std::string::npos) << md;
  const std::string note = "**Note:** The paper's numbers are for its Stackelberg–Nash game (Algorithm 1); this run flew the "
                           "pd_slot baseline, so the differences below are between two controllers";
  const size_t against = md.find("## This run against the paper");
  ASSERT_NE(against, std::string::npos);
  EXPECT_EQ(md.find(note), md.find("**Note:**", against)) << md;
  EXPECT_LT(md.find(note), md.find("| quantity | paper | this run | difference |")) << "the note comes before the numbers";
  EXPECT_NE(Slurp(run_dir / "report.html").find("<p><b>Note:</b> The paper's numbers are for its"), std::string::npos);
  // Algorithm 1 never ran: no flat figure of its iterations, and no mention of it.
  EXPECT_FALSE(fs::exists(run_dir / "figures" / "pi_iterations.svg"));
  EXPECT_EQ(md.find("pi_iterations"), std::string::npos) << md;
  EXPECT_NE(md.find("![figures/velocity_tracking.svg](figures/velocity_tracking.svg)"), std::string::npos);
  // The raw command is the baseline's, not Algorithm 1's.
  bool drawn = false;
  for (const Figure& f : BuildFigures(run::LoadRunFolder(run_dir))) {
    if (f.name != "velocity_tracking") continue;
    drawn = true;
    EXPECT_EQ(f.panels[0].series[0].label, "pd_slot (raw)");
  }
  EXPECT_TRUE(drawn);
}

TEST(Report, TheAirAndTheSafetyFilterAreSettingsThatDifferFromThePaper) {
  const TempDir dir("air");
  const fs::path run_dir = SimulatePaperWith(dir,
                                             "[wind]\nsteady_mps = [0, 10, 0]\n[turbulence]\nintensity = \"severe\"\nfield = \"per_uav\"\n"
                                             "[safety]\n[[gust]]\nstart_s = 5.0\nlength_m = 100.0\namplitude_mps = [0, 3, 0]\n",
                                             2.0);
  const std::string md = ReportOf(run_dir);
  // docs/scene-format.md: severe is W20 = 45 kt = 23.15 m/s; the filter's defaults.
  for (const char* row : {"| wind | calm | [0, 10, 0] m/s |",
                          "| turbulence | none | Dryden, W20 = 23.15 m/s (severe), per_uav field, seed 1 |",
                          "| gusts | none | at 5 s, 100 m, [0, 3, 0] m/s |",
                          "| safety filter | none | on: D = 7 m, sensing radius 60 m, α1 = 2 1/s, α2 = 2 1/s, τv = 1 s, "
                          "leader share 0.1, stall margin 2 m/s |"}) {
    EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  }
  EXPECT_EQ(md.find("| controller |"), std::string::npos) << "the game is the paper's";
  EXPECT_NE(md.find("**Note:** The paper's numbers are in calm air without a safety filter; this run had a steady wind, "
                    "turbulence, gusts and the safety filter on."),
            std::string::npos)
      << md;
  EXPECT_TRUE(fs::exists(run_dir / "figures" / "pi_iterations.svg")) << "the game calls Algorithm 1";
  // The paper's own setting: none of these rows, no note.
  const TempDir paper("calm");
  SimulateToFolder(paper, Paper(1.0));
  const std::string calm = ReportOf(paper);
  for (const char* key : {"| controller |", "| wind |", "| turbulence |", "| gusts |", "| safety filter |", "**Note:**"}) {
    EXPECT_EQ(calm.find(key), std::string::npos) << key;
  }
}

// Side by side, rows are matched by quantity: B's own ς2 row does not push
// its later numbers into A's rows.
TEST(Report, ComparedRunsAreMatchedRowByRow) {
  const TempDir dir("rows");
  fs::create_directories(dir / "ab");
  SimulateToFolder(dir / "a", Paper(1.0));
  Scenario other = Paper(1.0);
  other.converged_w_m2 = 5.0;
  SimulateToFolder(dir / "b", other);
  const run::RunData a = run::LoadRunFolder(dir / "a"), b = run::LoadRunFolder(dir / "b");
  WriteComparisonReport(a, dir / "a", b, dir / "b", dir / "ab", {});
  const std::string md = Slurp(dir / "ab" / "compare.md");
  std::map<std::string, ReportRow> ra, rb;
  for (const auto& r : CompareWithPaper(a)) ra[r.quantity] = r;
  for (const auto& r : CompareWithPaper(b)) rb[r.quantity] = r;
  ASSERT_EQ(rb.size(), ra.size() + 1);
  for (const auto& [q, r] : rb) {
    const std::string a_run = ra.count(q) ? ra.at(q).run : "–";
    const std::string line = "| " + q + " | " + r.paper + " | " + a_run + " | " + r.run + " |";
    EXPECT_NE(md.find(line), std::string::npos) << line << "\n" << md;
  }
}

// Only the paper's scenario (its seven UAVs, starts and slots, whatever the
// settings) is compared with the paper's Section 5: echelon_climb, and the
// paper's scene with one start moved by 1 m, get their own numbers alone.
TEST(Report, OnlyThePapersScenarioIsComparedWithThePaper) {
  const TempDir dir("scenario");
  fs::create_directories(dir / "p");
  const fs::path paper_run = SimulatePaperWith(dir / "p", "[wind]\nsteady_mps = [0.0, 3.0, 0.0]\n", 1.0);
  EXPECT_TRUE(IsPaperScenario(run::LoadRunFolder(paper_run)));
  const std::string paper_md = ReportOf(paper_run);
  EXPECT_NE(paper_md.find("## This run against the paper"), std::string::npos);
  EXPECT_NE(paper_md.find("## Settings that differ from the paper"), std::string::npos);

  Scenario moved = Paper(1.0);
  moved.uavs[2].position_m.x() += 1.0;
  SimulateToFolder(dir / "moved", moved);
  Scenario echelon = LoadSceneFile(std::string(UAVFORM_SOURCE_DIR) + "/scenes/echelon_climb.toml");
  echelon.t_end_s = 1.0;
  SimulateToFolder(dir / "echelon", echelon);
  for (const char* name : {"moved", "echelon"}) {
    EXPECT_FALSE(IsPaperScenario(run::LoadRunFolder(dir / name))) << name;
    const std::string md = ReportOf(dir / name), html = Slurp(dir / name / "report.html");
    for (const std::string& text : {md, html}) {
      EXPECT_EQ(text.find("against the paper"), std::string::npos) << name;
      EXPECT_EQ(text.find("differ from the paper"), std::string::npos) << name;
    }
    EXPECT_NE(md.find("## This run\n"), std::string::npos) << name << "\n" << md;
    EXPECT_NE(md.find("| quantity | this run |"), std::string::npos) << name;
    EXPECT_EQ(md.find("| quantity | paper |"), std::string::npos) << name;
  }
  // Two runs side by side: the paper's column only when both flew its scenario.
  const run::RunData p = run::LoadRunFolder(paper_run), m = run::LoadRunFolder(dir / "moved");
  fs::create_directories(dir / "pp");
  fs::create_directories(dir / "pm");
  WriteComparisonReport(p, paper_run, p, paper_run, dir / "pp", {});
  WriteComparisonReport(p, paper_run, m, dir / "moved", dir / "pm", {});
  EXPECT_NE(Slurp(dir / "pp" / "compare.md").find("## Both runs against the paper"), std::string::npos);
  const std::string pm = Slurp(dir / "pm" / "compare.md");
  EXPECT_EQ(pm.find("against the paper"), std::string::npos) << pm;
  EXPECT_NE(pm.find("## Both runs\n\n| quantity | A | B |"), std::string::npos) << pm;
}

}  // namespace
}  // namespace uavform::figures
