// Runs the uavform executable as a user would.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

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
  EXPECT_EQ(r.err, "uavform: error: " + scene.string() + ":2: airframe.mass_kg: must be positive, got -1\n");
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
