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

// A user's review: --out "" simulated the scene, then exited 1 ("cannot
// create output folder : Invalid argument").
TEST(Cli, AnEmptyOutFolderIsABadOptionRegression) {
  for (const char* cmd : {"simulate", "figures", "render"}) {
    const CliResult r = Exec(std::string(cmd) + " " + UAVFORM_SOURCE_DIR + "/scenes/paper_hexagon.toml --out ''");
    EXPECT_EQ(r.status, 2) << cmd << ": " << r.err;
    EXPECT_EQ(r.err, "uavform: error: --out: the output folder must not be empty\n") << cmd;
  }
}

// CLI11 checks required arguments first: `figures -x` said "TARGET is
// required", not that -x is no option of figures.
TEST(Cli, AnUnknownOptionIsNamedEvenWithoutTheRequiredArgumentRegression) {
  const struct {
    const char* args;
    const char* err;
  } cases[] = {
      {"figures -x", "uavform: error: The following argument was not expected: -x (see uavform --help)\n"},
      {"render --frobnicate", "uavform: error: The following argument was not expected: --frobnicate (see uavform --help)\n"},
      {"study merge --keep 3 -q", "uavform: error: The following argument was not expected: -q (see uavform --help)\n"},
      {"figures", "uavform: error: TARGET is required (see uavform --help)\n"},
      // A review: `uavform bogus` said only "A subcommand is required".
      {"bogus x", "uavform: error: unknown command \"bogus\" (the commands are simulate, render, run, figures, compare, "
                  "snapshot, study) (see uavform --help)\n"},
      {"", "uavform: error: A subcommand is required (see uavform --help)\n"},
  };
  for (const auto& c : cases) {
    const CliResult r = Exec(c.args);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_EQ(r.err, c.err) << c.args;
  }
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

// Issue 12 item 10: these options were checked only after the scene was
// simulated, leaving o/{trajectory.csv,w.csv,summary.json} behind.
TEST(Cli, OptionsCheckedOnlyAfterTheSceneIsSimulatedRegression) {
  const fs::path dir = FreshDir("late_options");
  std::ofstream(dir / "short.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 1.0");
  const std::string base = "render " + (dir / "short.toml").string() + " --out " + (dir / "o").string() + " --no-stills ";
  const std::pair<std::string, std::string> cases[] = {
      {"--size 64x64 --frames 5:3", "--frames: expected A:B, whole numbers 0 <= A < B (either may be empty), got \"5:3\""},
      {"--size 64x64 --frames 0:3 --video", "--video needs every frame: drop --frames A:B (or make it 0:) and --shard"},
      {"--size 64x64 --shard 1/2 --video", "--video needs every frame: drop --frames A:B (or make it 0:) and --shard"},
      {"--size 64x64 --mesh-forward +q", "--mesh-forward: expected one of +x, -x, +y, -y, +z, -z, got \"+q\""},
      {"--size 64x64 --mesh-up z", "--mesh-up: expected one of +x, -x, +y, -y, +z, -z, got \"z\""},
      {"--size 64x64 --mesh-forward +x --mesh-up +x", "--mesh-up: must be at right angles to --mesh-forward, got +x and +x"},
      {"--size 64x64 --mesh-forward -y --mesh-up +y", "--mesh-up: must be at right angles to --mesh-forward, got -y and +y"},
      {"--size 64x64 --mesh /nonexistent.glb", "--mesh: cannot open /nonexistent.glb: No such file or directory"},
      {"--size 64x64 --mesh " + dir.string(), "--mesh: cannot open " + dir.string() + ": it is a folder, not a file"},
      {"--size 64x64 --mesh /dev/zero", "--mesh: cannot open /dev/zero: it is not a regular file (a FIFO, socket or device)"},
      {"--size 321x181 --video", "--size: --video (H.264, 4:2:0) needs an even width and height, got 321x181"},
  };
  for (const auto& [option, message] : cases) {
    const CliResult r = Exec(base + option);
    EXPECT_EQ(r.status, 2) << option;
    EXPECT_EQ(r.err, "uavform: error: " + message + "\n") << option;
    EXPECT_FALSE(fs::exists(dir / "o")) << option;
    fs::remove_all(dir / "o");
  }
  // A bad mesh is bad input whatever is wrong with it (README: exit 2),
  // found before the simulation too: a file assimp cannot read, one with
  // lines but no triangles, and one that is flat along its forward axis.
  std::ofstream(dir / "lines.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n";
  std::ofstream(dir / "flat.obj") << "v 0 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n";
  const std::vector<std::pair<std::string, std::string>> meshes = {
      {"short.toml", "LoadMesh(): failed to open " + (dir / "short.toml").string() + ": "},
      {"lines.obj", "LoadMesh(): "},
      {"flat.obj", "NormalizeMesh(): the mesh has no extent along its forward axis"},
  };
  for (const auto& [file, message] : meshes) {
    const CliResult bad_mesh = Exec(base + "--size 64x64 --mesh " + (dir / file).string());
    EXPECT_EQ(bad_mesh.status, 2) << file;
    EXPECT_EQ(bad_mesh.err.rfind("uavform: error: " + message, 0), 0u) << bad_mesh.err;
    EXPECT_EQ(std::count(bad_mesh.err.begin(), bad_mesh.err.end(), '\n'), 1) << bad_mesh.err;
    EXPECT_FALSE(fs::exists(dir / "o")) << file;
  }
  // `run` always encodes videos: an odd size is refused before it simulates.
  const CliResult run = Exec("run " + (dir / "short.toml").string() + " --out " + (dir / "o").string() + " --size 321x180");
  EXPECT_EQ(run.status, 2);
  EXPECT_EQ(run.err, "uavform: error: --size: --video (H.264, 4:2:0) needs an even width and height, got 321x180\n");
  EXPECT_FALSE(fs::exists(dir / "o"));
  fs::remove_all(dir);
}

// Issue 12 item 11: negative numbers and trailing garbage were accepted
// (--frames -5:2 rendered 0-1, 3:-1 to the end, :0 nothing with exit 0).
TEST(Cli, NegativeNumbersAndTrailingGarbageAcceptedRegression) {
  const fs::path dir = FreshDir("strict");
  std::ofstream(dir / "short.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 1.0");
  const std::string base = "render " + (dir / "short.toml").string() + " --out " + (dir / "o").string() + " --no-stills ";
  const std::string frames = "--frames: expected A:B, whole numbers 0 <= A < B (either may be empty), got ";
  const std::string size = "--size: expected WxH, whole numbers from 16 to 8192, got ";
  const std::string shard = "--shard: expected K/N, whole numbers 0 <= K < N, got ";
  const std::pair<std::string, std::string> cases[] = {
      {"--frames -5:2", frames + "\"-5:2\""},      {"--frames 3:-1", frames + "\"3:-1\""},
      {"--frames :0", frames + "\":0\""},          {"--frames 1:1", frames + "\"1:1\""},
      {"--frames 3", frames + "\"3\""},            {"--frames +1:4", frames + "\"+1:4\""},
      {"--frames ' 1:4'", frames + "\" 1:4\""},    {"--frames 1:4x", frames + "\"1:4x\""},
      {"--frames 99999999999:", frames + "\"99999999999:\""},
      {"--size 64x64abc", size + "\"64x64abc\""},  {"--size -64x64", size + "\"-64x64\""},
      {"--size 64x", size + "\"64x\""},            {"--size 8x8", size + "\"8x8\""},
      {"--size 64X64", size + "\"64X64\""},        {"--size 9000x64", size + "\"9000x64\""},
      {"--shard 0/1x", shard + "\"0/1x\""},        {"--shard -1/2", shard + "\"-1/2\""},
      {"--shard 2/2", shard + "\"2/2\""},          {"--shard 0/0", shard + "\"0/0\""},
      {"--shard /2", shard + "\"/2\""},
  };
  for (const auto& [option, message] : cases) {
    const CliResult r = Exec(base + option);
    EXPECT_EQ(r.status, 2) << option;
    EXPECT_EQ(r.err, "uavform: error: " + message + "\n") << option;
    EXPECT_FALSE(fs::exists(dir / "o")) << option;
    fs::remove_all(dir / "o");
  }
  fs::remove_all(dir);
}

// Numbers CLI11 passed through its range checks: NaN compares false with
// every bound, and infinity passed "non-negative". --fps nan failed only after
// the simulation; --trail nan and --stretch nan rendered.
TEST(Cli, NonFiniteNumbersPassedTheRangeChecksRegression) {
  const fs::path dir = FreshDir("nonfinite");
  std::ofstream(dir / "short.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 1.0");
  const std::string base = "render " + (dir / "short.toml").string() + " --out " + (dir / "o").string() + " --no-stills ";
  const std::pair<std::string, std::string> cases[] = {
      {"--fps nan", "--fps: must be a finite number in [0.1, 240], got nan"},
      {"--fps 1e9", "--fps: must be a finite number in [0.1, 240], got 1e9"},
      {"--trail nan", "--trail: must be a finite number >= 0, got nan"},
      {"--trail inf", "--trail: must be a finite number >= 0, got inf"},
      {"--mesh-scale inf", "--mesh-scale: must be a finite number >= 0, got inf"},
      {"--stretch nan", "--stretch: must be a finite number >= 0, got nan"},
      {"--stretch -1", "--stretch: must be a finite number >= 0, got -1"},
  };
  for (const auto& [option, message] : cases) {
    const CliResult r = Exec(base + option);
    EXPECT_EQ(r.status, 2) << option;
    EXPECT_EQ(r.err, "uavform: error: " + message + " (see uavform --help)\n") << option;
    EXPECT_FALSE(fs::exists(dir / "o")) << option;
    fs::remove_all(dir / "o");
  }
  fs::remove_all(dir);
}

}  // namespace
