// Runs the uavform executable as a user would.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_util.hpp"

namespace {

using uavform::test::CliResult;
using uavform::test::Exec;
namespace fs = std::filesystem;

TEST(Cli, VersionAndHelp) {
  const CliResult v = Exec("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.out.rfind("uavform ", 0), 0u);
  const CliResult h = Exec("--help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.out.find("simulate"), std::string::npos);
}

TEST(Cli, BadSceneExitsWithStatus2OneLineAndWritesNothing) {
  const fs::path dir = fs::temp_directory_path() / "uavform_cli_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scene = dir / "bad.toml";
  std::ofstream(scene) << "[airframe]\nmass_kg = -1\n[formation]\nslots_m = [[1,0,0]]\n"
                          "[[uav]]\nid = \"a\"\nposition_m = [0,0,0]\n[[uav]]\nid = \"b\"\nposition_m = [1,0,0]\n";
  const fs::path out = dir / "out";
  const CliResult r = Exec("simulate " + scene.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: " + scene.string() + ":2: airframe.mass_kg: must be in [0.001, 1e6], got -1\n");
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(Cli, SimulateWritesTheRunFolder) {
  const fs::path out = fs::temp_directory_path() / "uavform_cli_run";
  fs::remove_all(out);
  const CliResult r = Exec("simulate " + std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("leader s4"), std::string::npos) << r.out;
  for (const char* f : {"trajectory.csv", "w.csv", "summary.json"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  fs::remove_all(out);
}

}  // namespace

namespace {

TEST(Cli, CompareExitsZeroForAMatchAndOneForADifference) {
  const std::string golden = std::string(UAVFORM_SOURCE_DIR) + "/tests/render/golden/";
  const CliResult same = Exec("compare " + golden + "inertial_auto.png " + golden + "inertial_auto.png");
  EXPECT_EQ(same.status, 0) << same.err;
  EXPECT_NE(same.out.find("bit-identical"), std::string::npos) << same.out;
  const fs::path diff = fs::temp_directory_path() / ("uavform_cli_diff_" + std::to_string(getpid()) + ".png");
  const CliResult other = Exec("compare " + golden + "inertial_auto.png " + golden + "relative_slots.png --diff " + diff.string());
  EXPECT_EQ(other.status, 1);
  EXPECT_NE(other.out.find("MISMATCH"), std::string::npos) << other.out;
  EXPECT_TRUE(fs::exists(diff));
  fs::remove(diff);
  // A missing image is bad input, not a difference.
  const CliResult missing = Exec("compare " + golden + "inertial_auto.png /nonexistent/b.png");
  EXPECT_EQ(missing.status, 2);
  EXPECT_EQ(missing.err, "uavform: error: ReadPng(/nonexistent/b.png): cannot open: No such file or directory\n");
}

TEST(Cli, BadBackgroundColourIsAnErrorBeforeAnythingIsRendered) {
  const fs::path out = fs::temp_directory_path() / ("uavform_cli_bg_" + std::to_string(getpid()));
  fs::remove_all(out);
  for (const char* bg : {"#12345g", "#zzzzzz", "123456", "#1234567"}) {
    const CliResult r = Exec("render --out " + out.string() + " --background '" + bg + "' " +
                             std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml");
    EXPECT_EQ(r.status, 2) << bg;
    EXPECT_EQ(r.err, std::string("uavform: error: --background: expected #rrggbb with six hex digits, got \"") + bg + "\"\n");
    EXPECT_FALSE(fs::exists(out)) << bg;
  }
}

TEST(Cli, FiguresOptionsAreCheckedBeforeTheSceneIsSimulated) {
  const fs::path out = fs::temp_directory_path() / ("uavform_cli_fig_" + std::to_string(getpid()));
  fs::remove_all(out);
  const std::string scene = std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml";
  const CliResult gif = Exec("figures " + scene + " --format png,gif --out " + out.string());
  EXPECT_EQ(gif.status, 2);
  EXPECT_EQ(gif.err, "uavform: error: --format: unknown figure format \"gif\" (use png, svg or pdf)\n");
  const CliResult cmp = Exec("figures " + scene + " --compare /nonexistent --out " + out.string());
  EXPECT_EQ(cmp.status, 2);
  EXPECT_EQ(cmp.err, "uavform: error: /nonexistent is not a run folder (no trajectory.csv)\n");
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, RenderAndFiguresRefuseAFolderWithoutATrajectory) {
  const fs::path dir = fs::temp_directory_path() / ("uavform_cli_empty_" + std::to_string(getpid()));
  fs::create_directories(dir);
  for (const char* cmd : {"render ", "figures "}) {
    const CliResult r = Exec(std::string(cmd) + dir.string());
    EXPECT_EQ(r.status, 2) << cmd;
    EXPECT_EQ(r.err, "uavform: error: " + dir.string() + " is a folder without trajectory.csv\n") << cmd;
  }
  fs::remove_all(dir);
}

}  // namespace

namespace {

using uavform::test::FreshDir;
using uavform::test::Replace;
using uavform::test::SceneB;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The issue 9 reproductions, through the binary: exit 2, one line naming the
// file, the line and the key, and no output folder (before: SIGSEGV, or exit 1
// with NaN in the message).
TEST(Cli, Issue9ReproductionsAreSceneErrorsRegression) {
  const fs::path dir = FreshDir("issue9");
  struct Case {
    const char* scene;
    const char* from;
    const char* to;
    std::string expected;  // after "FILE:"
  };
  const Case cases[] = {
      {"paper_hexagon.toml", "[ 30.0,   0.0, 0.0]", "[30.0, 1e308, 0.0]", "86: formation.slots_m[0][1]: must be in [-1e6, 1e6], got 1e308"},
      {"echelon_climb.toml", "position_m = [8.60, 16.93, 514.76]", "position_m = [8.60, -1e308, 514.76]",
       "35: uav[0].position_m[1]: must be in [-1e6, 1e6], got -1e308"},
      {"paper_hexagon.toml", "cd0 = 0.0102", "cd0 = 1e308", "36: airframe.cd0: must be in [0, 1], got 1e308"},
      {"paper_literal.toml", "cl0 = 0.1211", "cl0 = 16", "27: airframe.cl0: must be in [-1, 2], got 16"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const fs::path scene = dir / ("case" + std::to_string(k++) + ".toml");
    const std::string text = ReadText(std::string(UAVFORM_SOURCE_DIR) + "/scenes/" + c.scene);
    ASSERT_NE(text.find(c.from), std::string::npos) << c.from;
    std::ofstream(scene) << Replace(text, c.from, c.to);
    const fs::path out = dir / "out";
    const CliResult r = Exec("simulate " + scene.string() + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << c.to;
    EXPECT_EQ(r.err, "uavform: error: " + scene.string() + ":" + c.expected + "\n");
    EXPECT_FALSE(fs::exists(out)) << c.to;
  }
  fs::remove_all(dir);
}

// Issue 12 item 7: name = ".." wrote trajectory.csv, w.csv and summary.json
// into the working folder (out/.. is the working folder).
TEST(Cli, NameDotDotWritesOutsideOutRegression) {
  const fs::path dir = FreshDir("dotdot");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "name = \"rot_0\"", "name = \"..\"");
  const CliResult r = Exec("simulate b.toml", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: b.toml:1: name: must be a plain folder name for out/<name>/ (not \".\" or \"..\", "
                   "no \"/\" or \"\\\", no control characters, no leading \"-\", at most 255 bytes), got \"..\"\n");
  EXPECT_FALSE(fs::exists(dir / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

// Issue 12 item 8: an unflyable scene exited 1 with "alpha = 360.922 deg".
TEST(Cli, UnflyableSceneExitedOneWithASpuriousRootRegression) {
  const fs::path dir = FreshDir("unflyable");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "[flight]\n", "[airframe]\nmass_kg = 5000.0\n[flight]\n");
  const CliResult r = Exec("simulate " + (dir / "b.toml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("uavform: error: " + (dir / "b.toml").string() +
                            ":5: airframe.mass_kg: no level trim at V = 30.45 m/s with alpha in [-30, 30] deg: ", 0),
            0u) << r.err;
  EXPECT_EQ(r.err.find("360"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o"));
  fs::remove_all(dir);
}

// Issue 12 item 1: two UAVs and 13 slots took 72.9 s to assign exhaustively
// (13! permutations for 26 cases).
TEST(Cli, ExhaustiveAssignmentGrowsWithTheSlotsFactorialRegression) {
  const fs::path dir = FreshDir("slots13");
  std::string slots = "slots_m = [";
  for (int i = 0; i < 13; ++i) slots += (i ? ", [" : "[") + std::to_string(-10 - 5 * i) + ".0, 10.0, 0.0]";
  slots += "]\n";
  std::string scene = "name = \"slots13\"\n[simulation]\nt_end_s = 0.1\n[assignment]\nsolver = \"exhaustive\"\n"
                      "[formation]\n" + slots +
                      "[[uav]]\nid = \"a\"\nposition_m = [0.0, 0.0, 500.0]\n[[uav]]\nid = \"b\"\nposition_m = [-10.0, 5.0, 500.0]\n";
  std::ofstream(dir / "s.toml") << scene;
  const auto t0 = std::chrono::steady_clock::now();
  const CliResult r = Exec("simulate " + (dir / "s.toml").string() + " --out " + (dir / "o").string());
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("(exhaustive solver)"), std::string::npos) << r.out;
  EXPECT_LT(wall_s, 10.0);
  fs::remove_all(dir);
}

}  // namespace
