// Runs the uavform executable as a user would.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "sim/assignment.hpp"

namespace {

using uavform::test::CliResult;
using uavform::test::Exec;
using uavform::test::TempDir;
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
  const TempDir dir("cli_bad");
  const fs::path scene = dir / "bad.toml";
  std::ofstream(scene) << "[airframe]\nmass_kg = -1\n[formation]\nslots_m = [[1,0,0]]\n"
                          "[[uav]]\nid = \"a\"\nposition_m = [0,0,0]\n[[uav]]\nid = \"b\"\nposition_m = [1,0,0]\n";
  const fs::path out = dir / "out";
  const CliResult r = Exec("simulate " + scene.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: " + scene.string() + ":2: airframe.mass_kg: must be in [0.001, 1e6], got -1\n");
  EXPECT_FALSE(fs::exists(out));
}

// An empty --out is a bad option (exit 2, one line naming it) for every
// command that writes a folder, not a failure to create the folder "".
TEST(Cli, AnEmptyOutFolderIsABadOption) {
  for (const char* cmd : {"simulate", "figures", "render"}) {
    const CliResult r = Exec(std::string(cmd) + " " + UAVFORM_SOURCE_DIR + "/scenes/paper_hexagon.toml --out ''");
    EXPECT_EQ(r.status, 2) << cmd << ": " << r.err;
    EXPECT_EQ(r.err, "uavform: error: --out: the output folder must not be empty\n") << cmd;
  }
}

// An unknown option is named even when a required argument is missing as
// well: CLI11 checks required arguments first, and "TARGET is required"
// alone would hide that -x is no option of figures.
TEST(Cli, AnUnknownOptionIsNamedEvenWithoutTheRequiredArgument) {
  const struct {
    const char* args;
    const char* err;
  } cases[] = {
      {"figures -x", "uavform: error: The following argument was not expected: -x (see uavform --help)\n"},
      {"render --frobnicate", "uavform: error: The following argument was not expected: --frobnicate (see uavform --help)\n"},
      {"study merge --keep 3 -q", "uavform: error: The following argument was not expected: -q (see uavform --help)\n"},
      {"figures", "uavform: error: TARGET is required (see uavform --help)\n"},
      // An unknown command is named, with the list of the commands.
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
  const TempDir tmp("cli_run");
  const fs::path out = tmp / "out";
  const CliResult r = Exec("simulate " + std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("leader s4"), std::string::npos) << r.out;
  for (const char* f : {"trajectory.csv", "w.csv", "summary.json"}) EXPECT_TRUE(fs::exists(out / f)) << f;
}

// A shipped scene by name, from a folder without it, is the scene file of
// scenes/: the same trajectory, byte for byte; a file of that name comes first.
TEST(Cli, AShippedSceneByName) {
  const TempDir tmp("cli_scene_name");
  const CliResult by_name = Exec("simulate vee_nine --out by_name", tmp.path());
  ASSERT_EQ(by_name.status, 0) << by_name.err;
  const CliResult by_file =
      Exec("simulate " + std::string(UAVFORM_SOURCE_DIR) + "/scenes/vee_nine.toml --out by_file", tmp.path());
  ASSERT_EQ(by_file.status, 0) << by_file.err;
  EXPECT_EQ(uavform::test::Slurp(tmp / "by_name" / "trajectory.csv"), uavform::test::Slurp(tmp / "by_file" / "trajectory.csv"));
  std::ofstream(tmp / "vee_nine") << "name = 1\n";
  const CliResult file_first = Exec("simulate vee_nine --out x", tmp.path());
  EXPECT_EQ(file_first.status, 2);
  EXPECT_EQ(file_first.err.rfind("uavform: error: vee_nine:1:", 0), 0u) << file_first.err;
  const CliResult unknown = Exec("simulate no_such_scene --out x", tmp.path());
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("no_such_scene"), std::string::npos) << unknown.err;
}

}  // namespace

namespace {

using uavform::test::TempDir;

TEST(Cli, CompareExitsZeroForAMatchAndOneForADifference) {
  const std::string golden = std::string(UAVFORM_SOURCE_DIR) + "/tests/render/golden/";
  const CliResult same = Exec("compare " + golden + "inertial_auto.png " + golden + "inertial_auto.png");
  EXPECT_EQ(same.status, 0) << same.err;
  EXPECT_NE(same.out.find("bit-identical"), std::string::npos) << same.out;
  const TempDir tmp("cli_diff");
  const fs::path diff = tmp / "diff.png";
  const CliResult other = Exec("compare " + golden + "inertial_auto.png " + golden + "relative_slots.png --diff " + diff.string());
  EXPECT_EQ(other.status, 1);
  EXPECT_NE(other.out.find("MISMATCH"), std::string::npos) << other.out;
  EXPECT_TRUE(fs::exists(diff));
  // A missing image is bad input, not a difference.
  const CliResult missing = Exec("compare " + golden + "inertial_auto.png /nonexistent/b.png");
  EXPECT_EQ(missing.status, 2);
  EXPECT_EQ(missing.err, "uavform: error: ReadPng(/nonexistent/b.png): cannot open: No such file or directory\n");
}

TEST(Cli, BadBackgroundColourIsAnErrorBeforeAnythingIsRendered) {
  const TempDir tmp("cli_bg");
  const fs::path out = tmp / "out";
  for (const char* bg : {"#12345g", "#zzzzzz", "123456", "#1234567"}) {
    const CliResult r = Exec("render --out " + out.string() + " --background '" + bg + "' " +
                             std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml");
    EXPECT_EQ(r.status, 2) << bg;
    EXPECT_EQ(r.err, std::string("uavform: error: --background: expected #rrggbb with six hex digits, got \"") + bg + "\"\n");
    EXPECT_FALSE(fs::exists(out)) << bg;
  }
}

TEST(Cli, FiguresOptionsAreCheckedBeforeTheSceneIsSimulated) {
  const TempDir tmp("cli_fig");
  const fs::path out = tmp / "out";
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
  const TempDir dir("cli_empty");
  for (const char* cmd : {"render ", "figures "}) {
    const CliResult r = Exec(std::string(cmd) + dir.string());
    EXPECT_EQ(r.status, 2) << cmd;
    EXPECT_EQ(r.err, "uavform: error: " + dir.string() + " is a folder without trajectory.csv\n") << cmd;
  }
}

}  // namespace

namespace {

using uavform::test::TempDir;
using uavform::test::Replace;
using uavform::test::Slurp;
using uavform::test::SceneB;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Scene values outside their ranges (a slot offset or a position of 1e308,
// cd0 = 1e308, cl0 = 16), through the binary: exit 2, one line naming the
// file, the line and the key, and no output folder. Let through, such values
// would crash the simulator or stop it with NaN in the message.
TEST(Cli, OutOfRangeSceneValuesAreSceneErrors) {
  const TempDir dir("scene_ranges");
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
}

// name = ".." is a scene error, and nothing is written: out/.. is the
// working folder, where trajectory.csv, w.csv and summary.json must not land.
TEST(Cli, NameDotDotIsRefusedBeforeAnythingIsWritten) {
  const TempDir dir("dotdot");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "name = \"rot_0\"", "name = \"..\"");
  const CliResult r = Exec("simulate b.toml", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: b.toml:1: name: must be a plain folder name for out/<name>/ (not \".\" or \"..\", "
                   "no \"/\" or \"\\\", no control characters, no leading \"-\", at most 255 bytes), got \"..\"\n");
  EXPECT_FALSE(fs::exists(dir / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// A scene that cannot fly level is a scene error (exit 2) naming the key and
// the alpha range searched, with no root outside that range in the message.
TEST(Cli, AnUnflyableSceneIsASceneError) {
  const TempDir dir("unflyable");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "[flight]\n", "[airframe]\nmass_kg = 5000.0\n[flight]\n");
  const CliResult r = Exec("simulate " + (dir / "b.toml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("uavform: error: " + (dir / "b.toml").string() +
                            ":5: airframe.mass_kg: no level trim at V = 30.45 m/s with alpha in [-30, 30] deg: ", 0),
            0u) << r.err;
  EXPECT_EQ(r.err.find("360"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o"));
}

// Two UAVs and 13 slots are 26 cases for the exhaustive assignment (one
// follower into 13 slots, for each leader; assignment_test counts the
// work): the command runs it and finds the Hungarian method's optimum.
TEST(Cli, ExhaustiveAssignmentOfTwoUavsToThirteenSlotsFindsTheOptimum) {
  const TempDir dir("slots13");
  std::string slots = "slots_m = [";
  for (int i = 0; i < 13; ++i) slots += (i ? ", [" : "[") + std::to_string(-10 - 5 * i) + ".0, 10.0, 0.0]";
  slots += "]\n";
  std::string scene = "name = \"slots13\"\n[simulation]\nt_end_s = 0.1\n[assignment]\nsolver = \"exhaustive\"\n"
                      "[formation]\n" + slots +
                      "[[uav]]\nid = \"a\"\nposition_m = [0.0, 0.0, 500.0]\n[[uav]]\nid = \"b\"\nposition_m = [-10.0, 5.0, 500.0]\n";
  std::ofstream(dir / "s.toml") << scene;
  const CliResult r = Exec("simulate " + (dir / "s.toml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("(exhaustive solver)"), std::string::npos) << r.out;
  std::vector<Eigen::Vector3d> slot_offsets;
  for (int i = 0; i < 13; ++i) slot_offsets.emplace_back(-10 - 5 * i, 10, 0);
  const double optimum = uavform::SolveAssignmentPolynomial({{0, 0, 500}, {-10, 5, 500}}, slot_offsets).cost_m;
  const nlohmann::json summary = nlohmann::json::parse(Slurp(dir / "o" / "summary.json"));
  EXPECT_NEAR(summary.at("assignment_cost_m").get<double>(), optimum, 1e-9);
}

// Render options are checked before the scene is simulated: a bad one exits
// 2 and leaves no o/{trajectory.csv,w.csv,summary.json} behind.
TEST(Cli, RenderOptionsAreCheckedBeforeTheSceneIsSimulated) {
  const TempDir dir("late_options");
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
  EXPECT_EQ(run.err,
            "uavform: error: --size: the videos (H.264, 4:2:0) need an even width and height, got 321x180 (or give --no-video)\n");
  EXPECT_FALSE(fs::exists(dir / "o"));
  // Without ffmpeg, `run` stops before it simulates, naming the package and
  // --no-video; with --no-video it runs to the end.
  const CliResult no_ffmpeg = Exec("run " + (dir / "short.toml").string() + " --out " + (dir / "o").string(), {}, "PATH=/nonexistent");
  EXPECT_EQ(no_ffmpeg.status, 1);
  EXPECT_EQ(no_ffmpeg.err,
            "uavform: error: run encodes the videos with ffmpeg, which is not on PATH (Debian package: ffmpeg); install it, "
            "or give --no-video\n");
  EXPECT_FALSE(fs::exists(dir / "o"));
  const CliResult no_video = Exec("run " + (dir / "short.toml").string() + " --out " + (dir / "o").string() +
                                      " --no-video --size 161x90 --fps 1", {}, "PATH=/nonexistent");
  EXPECT_EQ(no_video.status, 0) << no_video.err;
  EXPECT_TRUE(fs::exists(dir / "o" / "inertial.png"));
  EXPECT_FALSE(fs::exists(dir / "o" / "inertial.mp4"));
}

// Frame ranges, sizes and shards are whole numbers in their range, with no
// sign and nothing after them: --frames -5:2, 3:-1 or :0 are bad options,
// not frames 0-1, the frames to the end, or no frame with exit 0.
TEST(Cli, NegativeNumbersAndTrailingGarbageAreRefused) {
  const TempDir dir("strict");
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
}

// Numbers outside their range are bad options before anything is simulated,
// NaN and infinity included: NaN compares false with every bound, and
// infinity is "non-negative", so CLI11's range checks alone let both through.
TEST(Cli, NonFiniteAndOutOfRangeNumbersAreRefused) {
  const TempDir dir("nonfinite");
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
}

}  // namespace
