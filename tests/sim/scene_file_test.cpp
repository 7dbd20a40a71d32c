#include "sim/scene_file.hpp"

#include <cmath>

#include "sim/airframe.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../test_files.hpp"
#include "test_util.hpp"

namespace uavform {
namespace {

namespace fs = std::filesystem;

// A valid three-UAV scene; each test breaks one line of it. Line numbers in the
// expected messages refer to this text.
constexpr const char* kBase =
    "name = \"tiny\"\n"                      // 1
    "[airframe]\n"                           // 2
    "mass_kg = 85.68\n"                      // 3
    "[formation]\n"                          // 4
    "slots_m = [[10, 0, 0], [0, 10, 0]]\n"   // 5
    "[[uav]]\n"                              // 6
    "id = \"a\"\n"                           // 7
    "position_m = [0, 0, 500]\n"             // 8
    "[[uav]]\n"                              // 9
    "id = \"b\"\n"                           // 10
    "position_m = [5, 5, 500]\n"             // 11
    "[[uav]]\n"                              // 12
    "id = \"c\"\n"                           // 13
    "position_m = [-5, 5, 500]\n";           // 14

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

std::string ErrorOf(const std::string& text, const std::string& source = "t.toml") {
  try {
    ParseScene(text, source);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SceneFile, BaseSceneIsValidAndTakesDefaults) {
  const Scenario s = ParseScene(kBase, "t.toml");
  EXPECT_EQ(s.name, "tiny");
  EXPECT_EQ(s.uavs.size(), 3u);
  EXPECT_EQ(s.slots_m.size(), 2u);
  EXPECT_DOUBLE_EQ(s.airframe.wing_area_m2, 2.508);  // Table 1
  EXPECT_DOUBLE_EQ(s.cruise_velocity_mps.x(), 30.45);  // Table 2
}

TEST(SceneFile, UnknownKey) {
  EXPECT_EQ(ErrorOf(Replace(kBase, "mass_kg = 85.68", "mass_kgg = 85.68")), "t.toml:3: airframe.mass_kgg: unknown key");
  EXPECT_EQ(ErrorOf(std::string(kBase) + "[sim]\nt_end_s = 3\n"), "t.toml:15: sim: unknown key");
}

TEST(SceneFile, WrongType) {
  EXPECT_EQ(ErrorOf(Replace(kBase, "mass_kg = 85.68", "mass_kg = \"heavy\"")),
            "t.toml:3: airframe.mass_kg: expected a number, got a string");
  EXPECT_EQ(ErrorOf(Replace(kBase, "position_m = [5, 5, 500]", "position_m = [5, 5]")),
            "t.toml:11: uav[1].position_m: expected an array of 3 numbers, got an array of 2");
}

TEST(SceneFile, MissingField) {
  EXPECT_EQ(ErrorOf(Replace(kBase, "position_m = [5, 5, 500]\n", "")), "t.toml:9: uav[1].position_m: missing required key");
  EXPECT_EQ(ErrorOf(Replace(kBase, "slots_m = [[10, 0, 0], [0, 10, 0]]\n", "")),
            "t.toml:4: formation.slots_m: missing required key");
}

TEST(SceneFile, NotANumber) {
  EXPECT_EQ(ErrorOf(Replace(kBase, "mass_kg = 85.68", "mass_kg = nan")), "t.toml:3: airframe.mass_kg: must be finite, got nan");
  EXPECT_EQ(ErrorOf(Replace(kBase, "[0, 0, 500]", "[0, inf, 500]")),
            "t.toml:8: uav[0].position_m[1]: must be finite, got inf");
}

TEST(SceneFile, NegativeMass) {
  EXPECT_EQ(ErrorOf(Replace(kBase, "mass_kg = 85.68", "mass_kg = -3")), "t.toml:3: airframe.mass_kg: must be in [0.001, 1e6], got -3");
}

TEST(SceneFile, FewerSlotsThanFollowers) {
  EXPECT_EQ(ErrorOf(Replace(kBase, "[[10, 0, 0], [0, 10, 0]]", "[[10, 0, 0]]")),
            "t.toml:5: formation.slots_m: has 1 slots for 2 followers; every follower needs a slot");
}

TEST(SceneFile, DuplicateIds) {
  EXPECT_EQ(ErrorOf(Replace(kBase, "id = \"c\"", "id = \"a\"")),
            "t.toml:13: uav[2].id: duplicate id \"a\" (first used on line 7)");
}

// A UAV id is what the run folder can hold: an id with a control character,
// a comma, a non-UTF-8 byte or more than 64 bytes is a scene error here, not
// a run folder the reader refuses (or a writer failure after the simulation).
TEST(SceneFile, UavIdsAreOnlyWhatTheRunFolderCanHold) {
  const std::string rule = "must be 1 to 64 bytes of UTF-8 without control characters, commas or quotes";
  EXPECT_EQ(ErrorOf(Replace(kBase, "id = \"c\"", "id = \"b\\tc\"")), "t.toml:13: uav[2].id: " + rule);
  EXPECT_EQ(ErrorOf(Replace(kBase, "id = \"c\"", "id = \"" + std::string(65, 'x') + "\"")), "t.toml:13: uav[2].id: " + rule);
  EXPECT_EQ(ErrorOf(Replace(kBase, "id = \"c\"", "id = \"" + std::string(63, 'x') + "\\u00fc\"")), "t.toml:13: uav[2].id: " + rule);  // 65 bytes
  EXPECT_EQ(ErrorOf(Replace(kBase, "id = \"c\"", "id = \"a,b\"")), "t.toml:13: uav[2].id: " + rule);
  EXPECT_EQ(ErrorOf(Replace(kBase, "id = \"c\"", "id = \"" + std::string(62, 'x') + "\\u00fc\"")), "(no error)");  // 64 bytes
}

TEST(SceneFile, UnreadableFile) {
  const ::uavform::test::TempDir d("no_such_scene");
  const fs::path missing = d / "missing.toml";
  try {
    LoadSceneFile(missing);
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_EQ(std::string(e.what()), missing.string() + ": cannot read scene file: No such file or directory");
    EXPECT_EQ(e.line(), 0);
  }
}

// A FIFO, a device or a folder given as the scene is refused unread: a FIFO
// would block `simulate` in open(), deaf to SIGTERM, and /dev/zero would be
// read until memory ran out.
TEST(SceneFile, AFifoOrDeviceIsRefusedUnread) {
  const std::string not_a_file = ": cannot read scene file: it is not a regular file (a FIFO, socket or device)";
  const ::uavform::test::TempDir d("scene_fifo");
  std::vector<fs::path> paths = {"/dev/zero", "/dev/null", d / "fifo.toml"};
  ::uavform::test::FifoThatUnblocks fifo(d / "fifo.toml");
  ASSERT_TRUE(fifo.ok());
  for (const fs::path& p : paths) {
    try {
      LoadSceneFile(p);
      ADD_FAILURE() << p;
    } catch (const BadInput& e) {
      EXPECT_EQ(std::string(e.what()), p.string() + not_a_file);
    }
  }
  fs::create_directories(d / "folder.toml");
  try {
    LoadSceneFile(d / "folder.toml");
    ADD_FAILURE();
  } catch (const BadInput& e) {
    EXPECT_EQ(std::string(e.what()), (d / "folder.toml").string() + ": cannot read scene file: it is a folder, not a file");
  }
}

TEST(SceneFile, SyntaxErrorNamesTheLine) {
  EXPECT_EQ(ErrorOf(Replace(kBase, "mass_kg = 85.68", "mass_kg = = 85.68")).rfind("t.toml:3: TOML syntax error: ", 0), 0u);
}

TEST(SceneFile, PinsAreChecked) {
  const std::string pinned = std::string(kBase) + "[assignment]\nleader = \"a\"\n[assignment.slots]\nb = 1\nc = 1\n";
  EXPECT_EQ(ErrorOf(pinned), "t.toml:19: assignment.slots.c: slot 1 is already given to b");
  EXPECT_EQ(ErrorOf(std::string(kBase) + "[assignment]\nleader = \"z\"\n"),
            "t.toml:16: assignment.leader: no UAV has id \"z\"");
}

TEST(SceneFile, IntegratorIsCvodeUnlessTheSceneSaysArkode) {
  EXPECT_EQ(ParseScene(kBase, "t.toml").integrator, IntegratorKind::kCvode);
  const std::string arkode = std::string(kBase) + "[simulation]\nintegrator = \"arkode\"\n";
  EXPECT_EQ(ParseScene(arkode, "t.toml").integrator, IntegratorKind::kArkode);
  EXPECT_EQ(ErrorOf(std::string(kBase) + "[simulation]\nintegrator = \"rk4\"\n"),
            "t.toml:16: simulation.integrator: must be \"cvode\" or \"arkode\", got \"rk4\"");
  EXPECT_EQ(ErrorOf(std::string(kBase) + "[simulation]\nintegrator = 4\n"),
            "t.toml:16: simulation.integrator: expected a string, got an integer");
}

TEST(SceneFile, Chi0IsFixedUnlessTheSceneSaysPrevious) {
  const Scenario fixed = ParseScene(kBase, "t.toml");
  EXPECT_EQ(fixed.chi0_start, Chi0Start::kFixed);
  EXPECT_EQ(fixed.sng.chi0, Eigen::Vector3d(1, 1, 1));
  const Scenario previous = ParseScene(std::string(kBase) + "[game]\nchi0 = \"previous\"\n", "t.toml");
  EXPECT_EQ(previous.chi0_start, Chi0Start::kPrevious);
  EXPECT_EQ(previous.sng.chi0, Eigen::Vector3d(1, 1, 1));  // the first call's start
  EXPECT_EQ(ParseScene(std::string(kBase) + "[game]\nchi0 = [2, 2, 2]\n", "t.toml").chi0_start, Chi0Start::kFixed);
  EXPECT_EQ(ErrorOf(std::string(kBase) + "[game]\nchi0 = \"last\"\n"),
            "t.toml:16: game.chi0: expected an array of 3 numbers or \"previous\", got \"last\"");
}

TEST(SceneFile, ShippedScenesAreValid) {
  for (const char* name : {"paper_hexagon", "paper_literal", "vee_nine", "echelon_climb", "swarm_64"}) {
    EXPECT_NO_THROW(LoadSceneFile(test::SourcePath(std::string("scenes/") + name + ".toml"))) << name;
  }
}

TEST(SceneFile, BuiltinSceneIsThePaperScene) {
  const Scenario builtin = ParseScene(BuiltinPaperScene(), "builtin");
  const Scenario file = test::PaperScene();
  EXPECT_EQ(builtin.name, file.name);
  EXPECT_EQ(builtin.uavs.size(), file.uavs.size());
  EXPECT_EQ(builtin.pinned_slots, file.pinned_slots);
}

// A shipped scene's text with one piece replaced, and the line of that piece
// (counted here, independently of the parser).
struct Edited {
  std::string text;
  int line;
};
Edited EditShipped(const std::string& scene, const std::string& from, const std::string& to) {
  std::ifstream in(test::SourcePath("scenes/" + scene));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  return {text.replace(at, from.size(), to), line};
}

std::string ErrorOfShipped(const std::string& scene, const std::string& from, const std::string& to, int* line) {
  const Edited e = EditShipped(scene, from, to);
  *line = e.line;
  return ErrorOf(e.text, scene);
}

// A slot offset of 1e308 is a scene error naming its line: every assignment
// cost would overflow, and the simulator crash.
TEST(SceneFile, ASlotOffsetOf1e308IsRefused) {
  int line = 0;
  const std::string e = ErrorOfShipped("paper_hexagon.toml", "[ 30.0,   0.0, 0.0]", "[30.0, 1e308, 0.0]", &line);
  EXPECT_EQ(line, 86);
  EXPECT_EQ(e, "paper_hexagon.toml:86: formation.slots_m[0][1]: must be in [-1e6, 1e6], got 1e308");
}

// A UAV at y = -1e308 is a scene error naming its line (the simulator would
// crash on it too).
TEST(SceneFile, APositionOfMinus1e308IsRefused) {
  int line = 0;
  const std::string e =
      ErrorOfShipped("echelon_climb.toml", "position_m = [8.60, 16.93, 514.76]", "position_m = [8.60, -1e308, 514.76]", &line);
  EXPECT_EQ(line, 35);
  EXPECT_EQ(e, "echelon_climb.toml:35: uav[0].position_m[1]: must be in [-1e6, 1e6], got -1e308");
}

// cd0 = 1e308 is a scene error naming its line, not a failure at run time
// with NaN in its message.
TEST(SceneFile, ADragCoefficientOf1e308IsRefused) {
  int line = 0;
  const std::string e = ErrorOfShipped("paper_hexagon.toml", "cd0 = 0.0102", "cd0 = 1e308", &line);
  EXPECT_EQ(line, 36);
  EXPECT_EQ(e, "paper_hexagon.toml:36: airframe.cd0: must be in [0, 1], got 1e308");
}

// cl0 = 16 is a scene error naming its line, not a failure at run time
// after a "trim" at alpha = -163 deg.
TEST(SceneFile, ALiftCoefficientOf16IsRefused) {
  int line = 0;
  const std::string e = ErrorOfShipped("paper_literal.toml", "cl0 = 0.1211", "cl0 = 16", &line);
  EXPECT_EQ(line, 27);
  EXPECT_EQ(e, "paper_literal.toml:27: airframe.cl0: must be in [-1, 2], got 16");
}

// Integers are range-checked at their full 64 bits: cut to 32 bits first,
// 2^32 + 1 iterations would run as 1 and slot 2^32 + 2 would pin slot 2.
TEST(SceneFile, IntegersAreRangeCheckedAtFullWidth) {
  EXPECT_EQ(ErrorOf(std::string(kBase) + "[game]\nmax_iterations = 4294967297\n"),
            "t.toml:16: game.max_iterations: must be in [1, 1000000], got 4294967297");
  EXPECT_EQ(ErrorOf(std::string(kBase) + "[game]\nmax_iterations = -9223372036854775808\n"),
            "t.toml:16: game.max_iterations: must be in [1, 1000000], got -9223372036854775808");
  EXPECT_EQ(ErrorOf(std::string(kBase) + "[assignment]\nleader = \"a\"\n[assignment.slots]\nb = 4294967298\nc = 1\n"),
            "t.toml:18: assignment.slots.b: slot must be in 1..2, got 4294967298");
}

// The name is one plain path component: name = ".." would put the run
// folder's files into the working folder (out/..).
TEST(SceneFile, TheNameIsOnePlainFolderName) {
  const std::string rule =
      "must be a plain folder name for out/<name>/ (not \".\" or \"..\", no \"/\" or \"\\\", no control characters, "
      "no leading \"-\", at most 255 bytes), got ";
  auto named = [](const std::string& toml_value) { return Replace(kBase, "name = \"tiny\"", "name = " + toml_value); };
  EXPECT_EQ(ErrorOf(named("\"..\"")), "t.toml:1: name: " + rule + "\"..\"");
  EXPECT_EQ(ErrorOf(named("\".\"")), "t.toml:1: name: " + rule + "\".\"");
  EXPECT_EQ(ErrorOf(named("\"\"")), "t.toml:1: name: " + rule + "\"\"");
  EXPECT_EQ(ErrorOf(named("\"a/b\"")), "t.toml:1: name: " + rule + "\"a/b\"");
  EXPECT_EQ(ErrorOf(named("'a\\b'")), "t.toml:1: name: " + rule + "\"a\\b\"");
  EXPECT_EQ(ErrorOf(named("\"-rf\"")), "t.toml:1: name: " + rule + "\"-rf\"");
  EXPECT_EQ(ErrorOf(named("\"tab\\there\"")), "t.toml:1: name: " + rule + "\"tab\\x09here\"");
  EXPECT_EQ(ErrorOf(named("\"" + std::string(256, 'n') + "\"")), "t.toml:1: name: " + rule + "\"" + std::string(256, 'n') + "\"");
  EXPECT_NO_THROW(ParseScene(named("\"" + std::string(255, 'n') + "\""), "t.toml"));
  EXPECT_NO_THROW(ParseScene(named("\"..x\""), "t.toml"));  // dots inside a name are fine
  // Without a name key the file's stem is the name, and it obeys the same rule.
  const std::string unnamed = Replace(kBase, "name = \"tiny\"\n", "");
  EXPECT_EQ(ErrorOf(unnamed, "-x.toml"), "-x.toml:1: name: " + rule + "\"-x\" (taken from the file name: set name)");
  EXPECT_EQ(ParseScene(unnamed, "dir/my_scene.toml").name, "my_scene");
}

// A scene that cannot fly level (mass_kg = 5000) is a scene error naming the
// file, line and key, the alpha range searched and every number the trim
// depends on.
// The share of the weight the wing can carry at 30 deg, by hand with the ISA
// density at 500 m (1.16727 kg/m^3): 0.09662.
TEST(SceneFile, AnUnflyableSceneIsASceneError) {
  EXPECT_EQ(ErrorOf(Replace(kBase, "mass_kg = 85.68", "mass_kg = 5000")),
            "t.toml:3: airframe.mass_kg: no level trim at V = 30.45 m/s with alpha in [-30, 30] deg: lift and the "
            "thrust's vertical part carry at most 0.09662 times the weight (49033 N), at alpha = 30 deg (airframe.mass_kg = "
            "5000, airframe.wing_area_m2 = 2.508, airframe.cl0 = 0.1211, airframe.cl_alpha_per_rad = 5.397, airframe.cd0 = "
            "0.0102, airframe.k_induced = 0.1073, flight.cruise_velocity_mps = [30.45, 0, 0], flight.altitude_m = 500 "
            "(1.1673 kg/m^3), flight.gravity_mps2 = 9.80665)");
}

// v_min_mps must be below the cruise speed: at or above it, every run would
// stop at t = 0.
TEST(SceneFile, VMinMustBeBelowTheCruiseSpeed) {
  EXPECT_EQ(ErrorOf(std::string(kBase) + "[simulation]\nv_min_mps = 31.0\n"),
            "t.toml:16: simulation.v_min_mps: must be below the cruise speed |flight.cruise_velocity_mps| = 30.45 m/s "
            "(the run would stop at t = 0), got 31");
  EXPECT_EQ(ErrorOf(std::string(kBase) + "[simulation]\nv_min_mps = 30.45\n"),
            "t.toml:16: simulation.v_min_mps: must be below the cruise speed |flight.cruise_velocity_mps| = 30.45 m/s "
            "(the run would stop at t = 0), got 30.45");
  EXPECT_NO_THROW(ParseScene(std::string(kBase) + "[simulation]\nv_min_mps = 30.4\n", "t.toml"));
}

// Every range of docs/scene-format.md, each as its exact message: the file,
// the line of the offending key, the key (with the component for arrays)
// and the range.
TEST(SceneFile, EveryRangeIsCheckedWordForWord) {
  struct Case {
    std::string section, key_value, expected;
  };
  // A key in its own [section] appended to kBase lands on line 16.
  const Case appended[] = {
      {"simulation", "t_end_s = 0", "simulation.t_end_s: must be in [0.001, 1e5], got 0"},
      {"simulation", "t_end_s = 1e6", "simulation.t_end_s: must be in [0.001, 1e5], got 1e6"},
      {"simulation", "control_rate_hz = 0.01", "simulation.control_rate_hz: must be in [0.1, 10000], got 0.01"},
      {"simulation", "output_rate_hz = 2e4", "simulation.output_rate_hz: must be in [0.1, 10000], got 20000"},
      {"simulation", "rtol = 0.1", "simulation.rtol: must be in [1e-12, 0.01], got 0.1"},
      {"simulation", "v_min_mps = -1", "simulation.v_min_mps: must be in [0, 300], got -1"},
      {"simulation", "gamma_max_deg = 90", "simulation.gamma_max_deg: must be in [1, 89], got 90"},
      {"flight", "altitude_m = 20000", "flight.altitude_m: must be in [-500, 10000], got 20000"},
      {"flight", "gravity_mps2 = 0", "flight.gravity_mps2: must be in [0.1, 30], got 0"},
      {"flight", "relative_origin_m = [0, 2e6, 0]", "flight.relative_origin_m[1]: must be in [-1e6, 1e6], got 2e6"},
      {"flight", "cruise_velocity_mps = [30, 0, 1]", "flight.cruise_velocity_mps: the baseline motion must be level (z = 0), got [30, 0, 1]"},
      {"flight", "cruise_velocity_mps = [0.5, 0.5, 0]", "flight.cruise_velocity_mps: the cruise speed must be in [1, 300] m/s, got 0.707107 from [0.5, 0.5, 0]"},
      {"flight", "cruise_velocity_mps = [300, 300, 0]", "flight.cruise_velocity_mps: the cruise speed must be in [1, 300] m/s, got 424.264 from [300, 300, 0]"},
      {"game", "q_leader = [1, 1e7, 1]", "game.q_leader[1]: must be in [1e-6, 1e6], got 1e7"},
      {"game", "r_leader = [0, 1, 1]", "game.r_leader[0]: must be in [1e-6, 1e6], got 0"},
      {"game", "q_follower = [1, 1, -1]", "game.q_follower[2]: must be in [1e-6, 1e6], got -1"},
      {"game", "r_follower = [1, 1e-7, 1]", "game.r_follower[1]: must be in [1e-6, 1e6], got 1e-7"},
      {"game", "c = [0.2, -0.1, 0.2]", "game.c[1]: must be in [0, 10], got -0.1"},
      {"game", "d = [11, 0.4, 0.4]", "game.d[0]: must be in [0, 10], got 11"},
      {"game", "weight_scale = 0", "game.weight_scale: must be in [1e-6, 1e6], got 0"},
      {"game", "chi0 = [1, 0, 1]", "game.chi0[1]: must be in [-1e6, -1e-6] or [1e-6, 1e6] (no zero: its sign selects the stabilising root), got 0"},
      {"game", "chi0 = [1, 1, -2e6]", "game.chi0[2]: must be in [-1e6, -1e-6] or [1e-6, 1e6] (no zero: its sign selects the stabilising root), got -2e6"},
      {"game", "tolerance = 0", "game.tolerance: must be in [1e-12, 1000], got 0"},
      {"game", "max_iterations = 0", "game.max_iterations: must be in [1, 1000000], got 0"},
      {"game", "max_iterations = 1.5", "game.max_iterations: expected an integer, got a floating-point number"},
      {"game", "converged_w_m2 = 1e13", "game.converged_w_m2: must be in [1e-12, 1e12], got 1e13"},
      {"limiter", "dv_max_mps = 0", "limiter.dv_max_mps: must be in [0.001, 300], got 0"},
      {"limiter", "kind = \"soft\"", "limiter.kind: must be \"none\", \"clamp\" or \"tanh\", got \"soft\""},
      {"autopilot", "kp = [3000, -1, 10]", "autopilot.kp[1]: must be in [0, 1e6], got -1"},
      {"autopilot", "kd = [300, 0.3, 1e7]", "autopilot.kd[2]: must be in [0, 1e6], got 1e7"},
      {"autopilot", "actuator_tau_s = [0.05, 0, 0.05]", "autopilot.actuator_tau_s[1]: must be in [0.001, 10], got 0"},
      {"autopilot", "thrust_min_N = -1", "autopilot.thrust_min_N: must be in [0, 1e7], got -1"},
      {"autopilot", "thrust_max_N = 2e7", "autopilot.thrust_max_N: must be in [0, 1e7], got 2e7"},
      {"autopilot", "thrust_max_N = 0", "autopilot.thrust_max_N: must exceed thrust_min_N = 0, got 0"},
      {"autopilot", "alpha_min_deg = -45", "autopilot.alpha_min_deg: must be in [-30, 30], got -45"},
      {"autopilot", "alpha_max_deg = 31", "autopilot.alpha_max_deg: must be in [-30, 30], got 31"},
      {"autopilot", "alpha_max_deg = -10", "autopilot.alpha_max_deg: must exceed alpha_min_deg = -10, got -10"},
      {"autopilot", "bank_max_deg = 0", "autopilot.bank_max_deg: must be in [0.1, 89], got 0"},
      // The trim (alpha 5.237 deg, T 69.11 N at 30.45 m/s) outside the input limits.
      {"autopilot", "alpha_max_deg = 5", "autopilot.alpha_max_deg: the trim at V = 30.45 m/s needs alpha = 5.237 deg, above "
                                         "alpha_max_deg = 5; widen the limit, or change the airframe or the cruise speed"},
      {"autopilot", "alpha_min_deg = 6", "autopilot.alpha_min_deg: the trim at V = 30.45 m/s needs alpha = 5.237 deg, below "
                                         "alpha_min_deg = 6; widen the limit, or change the airframe or the cruise speed"},
      {"autopilot", "thrust_max_N = 50", "autopilot.thrust_max_N: the trim at V = 30.45 m/s needs a thrust of 69.11 N, above "
                                         "thrust_max_N = 50; widen the limit, or change the airframe or the cruise speed"},
      {"autopilot", "thrust_min_N = 100", "autopilot.thrust_min_N: the trim at V = 30.45 m/s needs a thrust of 69.11 N, below "
                                          "thrust_min_N = 100; widen the limit, or change the airframe or the cruise speed"},
      {"game", "c = [0.2, 0.2, 2]", "game.c: K = 1 - N c d must be positive on every axis (policy (29)); on axis z N = 2 "
                                    "followers, c = 2 and d = 0.4 give K = -0.6: lower game.c or game.d, or fly fewer UAVs"},
      {"assignment", "solver = \"greedy\"", "assignment.solver: must be \"auto\", \"exhaustive\" or \"polynomial\", got \"greedy\""},
  };
  for (const Case& c : appended) {
    EXPECT_EQ(ErrorOf(std::string(kBase) + "[" + c.section + "]\n" + c.key_value + "\n"), "t.toml:16: " + c.expected)
        << c.key_value;
  }
  // [airframe] keys in place of mass_kg on line 3.
  const std::pair<std::string, std::string> airframe[] = {
      {"mass_kg = 0.0005", "airframe.mass_kg: must be in [0.001, 1e6], got 5e-4"},
      {"mass_kg = 2e6", "airframe.mass_kg: must be in [0.001, 1e6], got 2e6"},
      {"wing_area_m2 = 0", "airframe.wing_area_m2: must be in [1e-4, 10000], got 0"},
      {"length_m = 200", "airframe.length_m: must be in [0.01, 100], got 200"},
      {"semi_span_m = 0.001", "airframe.semi_span_m: must be in [0.01, 100], got 0.001"},
      {"cg_fraction = 1.5", "airframe.cg_fraction: must be in [0, 1], got 1.5"},
      {"cl0 = -2", "airframe.cl0: must be in [-1, 2], got -2"},
      {"cl_alpha_per_rad = 0", "airframe.cl_alpha_per_rad: must be in [0.1, 10], got 0"},
      {"cd0 = -0.01", "airframe.cd0: must be in [0, 1], got -0.01"},
      {"k_induced = 2", "airframe.k_induced: must be in [0, 1], got 2"},
  };
  for (const auto& [key_value, expected] : airframe) {
    EXPECT_EQ(ErrorOf(Replace(kBase, "mass_kg = 85.68", key_value)), "t.toml:3: " + expected) << key_value;
  }
  // Per-UAV keys appended to the last [[uav]] land on line 15.
  const std::pair<std::string, std::string> uav[] = {
      {"speed_mps = 0", "uav[2].speed_mps: must be in (0, 300], got 0"},
      {"speed_mps = 301", "uav[2].speed_mps: must be in (0, 300], got 301"},
      {"speed_mps = 9", "uav[2].speed_mps: must be at least simulation.v_min_mps = 10 (the run would stop at t = 0), got 9"},
      {"gamma_deg = 85", "uav[2].gamma_deg: must be in [-80, 80], got 85"},
      {"heading_deg = 400", "uav[2].heading_deg: must be in [-360, 360], got 400"},
  };
  for (const auto& [key_value, expected] : uav) {
    EXPECT_EQ(ErrorOf(std::string(kBase) + key_value + "\n"), "t.toml:15: " + expected) << key_value;
  }
  EXPECT_EQ(ErrorOf(Replace(kBase, "[airframe]\n", "[simulation]\ngamma_max_deg = 30\n[airframe]\n") + "gamma_deg = -40\n"),
            "t.toml:17: uav[2].gamma_deg: must be within simulation.gamma_max_deg = 30 (the run would stop at t = 0), got -40");
  EXPECT_EQ(ErrorOf(Replace(kBase, "[[10, 0, 0], [0, 10, 0]]", "[[10, 0, 0], [0, 10, -1.5e6]]")),
            "t.toml:5: formation.slots_m[1][2]: must be in [-1e6, 1e6], got -1500000");
  EXPECT_EQ(ErrorOf(Replace(kBase, "[0, 0, 500]", "[1000001, 0, 500]")),
            "t.toml:8: uav[0].position_m[0]: must be in [-1e6, 1e6], got 1000001");
}

// The bounds on the run's size: control samples and trajectory rows.
TEST(SceneFile, RunSizeIsBoundedWordForWord) {
  EXPECT_EQ(ErrorOf(std::string(kBase) + "[simulation]\nt_end_s = 1e5\ncontrol_rate_hz = 200\n"),
            "t.toml:17: simulation.control_rate_hz: t_end_s * control_rate_hz = 1e5 * 200 = 2e7 control samples, above the "
            "limit of 1e7: lower t_end_s or control_rate_hz");
  EXPECT_NO_THROW(ParseScene(std::string(kBase) + "[simulation]\nt_end_s = 1e5\n", "t.toml"));  // 5e6 samples, 1.5e7 rows
  EXPECT_EQ(ErrorOf(std::string(kBase) + "[simulation]\nt_end_s = 1e5\noutput_rate_hz = 100\ncontrol_rate_hz = 10\n"),
            "t.toml:17: simulation.output_rate_hz: t_end_s * output_rate_hz * UAVs = 1e5 * 100 * 3 = 3e7 trajectory rows, "
            "above the limit of 2e7 (about 6.5 GB of trajectory.csv): lower t_end_s, output_rate_hz or the number of UAVs");
  const std::string base4 = Replace(kBase, "[[10, 0, 0], [0, 10, 0]]", "[[10, 0, 0], [0, 10, 0], [0, -10, 0], [-10, 0, 0]]");
  // Exactly at the bound is allowed: 1e5 s * 50 Hz * 4 UAVs = 2e7 rows.
  EXPECT_NO_THROW(ParseScene(base4 + "[simulation]\nt_end_s = 1e5\ncontrol_rate_hz = 10\n"
                                                  "[[uav]]\nid = \"d\"\nposition_m = [9, 9, 500]\n", "t.toml"));
  EXPECT_EQ(ErrorOf(base4 + "[simulation]\nt_end_s = 1e5\ncontrol_rate_hz = 10\n"
                                         "[[uav]]\nid = \"d\"\nposition_m = [9, 9, 500]\n[[uav]]\nid = \"e\"\nposition_m = [-9, 9, 500]\n"),
            "t.toml:16: simulation.t_end_s: t_end_s * output_rate_hz * UAVs = 1e5 * 50 * 5 = 2.5e7 trajectory rows, above the "
            "limit of 2e7 (about 6.5 GB of trajectory.csv): lower t_end_s, output_rate_hz or the number of UAVs");
}

// UAV and slot counts, and the exhaustive search's count of choices.
TEST(SceneFile, CountsAreBoundedWordForWord) {
  std::string many = Replace(kBase, "[[10, 0, 0], [0, 10, 0]]", "[[10, 0, 0], [0, 10, 0], [0, -10, 0], [-10, 0, 0], [-10, 10, 0], "
                                                                "[-10, -10, 0], [10, 10, 0], [10, -10, 0], [20, 0, 0], [0, 20, 0]]");
  for (int i = 0; i < 8; ++i) {
    many += "[[uav]]\nid = \"x" + std::to_string(i) + "\"\nposition_m = [" + std::to_string(20 * i) + ", 40, 500]\n";
  }
  // 11 UAVs and 10 slots: 11 * 10! = 39 916 800 choices.
  EXPECT_EQ(ErrorOf(many + "[assignment]\nsolver = \"exhaustive\"\n"),
            "t.toml:40: assignment.solver: the exhaustive search would enumerate 39916800 leader and mapping choices (11 UAVs, "
            "10 slots: N M!/(M-N+1)!), above its limit of 3628800: use \"polynomial\" (exact, O(N^3 M))");
  EXPECT_NO_THROW(ParseScene(many + "[assignment]\nsolver = \"polynomial\"\n", "t.toml"));
  // Two UAVs and 13 slots: 26 choices, fine for the exhaustive search.
  std::string slots13 = "[formation]\nslots_m = [";
  for (int i = 0; i < 13; ++i) slots13 += std::string(i ? ", " : "") + "[" + std::to_string(-5 * i) + ", 10, 0]";
  slots13 += "]\n[[uav]]\nid = \"a\"\nposition_m = [0, 0, 500]\n[[uav]]\nid = \"b\"\nposition_m = [5, 5, 500]\n";
  EXPECT_NO_THROW(ParseScene(slots13 + "[assignment]\nsolver = \"exhaustive\"\n", "t.toml"));

  std::string slots1001 = "[formation]\nslots_m = [";
  for (int i = 0; i < 1001; ++i) slots1001 += std::string(i ? ", " : "") + "[" + std::to_string(i) + ", 0, 0]";
  slots1001 += "]\n[[uav]]\nid = \"a\"\nposition_m = [0, 0, 500]\n[[uav]]\nid = \"b\"\nposition_m = [5, 5, 500]\n";
  EXPECT_EQ(ErrorOf(slots1001), "t.toml:2: formation.slots_m: at most 1000 slots, got 1001");
  std::string uavs501 = "[formation]\nslots_m = [[1, 0, 0]]\n";
  for (int i = 0; i < 501; ++i) uavs501 += "[[uav]]\nid = \"u" + std::to_string(i) + "\"\nposition_m = [" + std::to_string(i) + ", 0, 500]\n";
  EXPECT_EQ(ErrorOf(uavs501), "t.toml:3: uav: at most 500 UAVs, got 501");
  EXPECT_EQ(ErrorOf("[formation]\nslots_m = [[1, 0, 0]]\n[[uav]]\nid = \"a\"\nposition_m = [0, 0, 500]\n"),
            "t.toml:3: uav: a formation needs at least two UAVs, got 1");
}

}  // namespace
}  // namespace uavform

namespace uavform {
namespace {

// kBase plus one table at its end (line 15 on): each case is a mistake in
// the air, safety or controller tables, with its exact message.
TEST(SceneFile, AirSafetyAndControllerKeysAreCheckedWithTheirRanges) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[wind]\nsteady_mps = [0, 60, 0]\n", "t.toml:16: wind.steady_mps[1]: must be in [-50, 50], got 60"},
      {"[wind]\nshear = \"exp\"\n", "t.toml:16: wind.shear: must be \"none\" or \"log\", got \"exp\""},
      {"[wind]\nz0_m = 0\n", "t.toml:16: wind.z0_m: must be in [0.001, 5], got 0"},
      {"[wind]\nground_altitude_m = 600\n", "t.toml:16: wind.ground_altitude_m: must be below flight.altitude_m = 500, got 600"},
      {"[wind]\nsteady_mps = [25, 0, 0]\n",
       "t.toml:16: wind.steady_mps: simulation.v_min_mps = 10 must be below the cruise airspeed 5.45 m/s in this wind (the run "
       "would stop at t = 0)"},
      {"[turbulence]\nintensity = \"strong\"\n",
       "t.toml:16: turbulence.intensity: must be \"light\", \"moderate\" or \"severe\" (W20 = 15, 30, 45 kt), got \"strong\""},
      {"[turbulence]\nintensity = \"light\"\nw20_mps = 5.0\n", "t.toml:17: turbulence.w20_mps: give intensity or w20_mps, not both"},
      {"[turbulence]\nw20_mps = 80.0\n", "t.toml:16: turbulence.w20_mps: must be in [0, 50], got 80"},
      {"[turbulence]\nmodel = \"karman\"\n", "t.toml:16: turbulence.model: must be \"none\" or \"dryden\", got \"karman\""},
      {"[turbulence]\nfield = \"cells\"\n", "t.toml:16: turbulence.field: must be \"frozen\" or \"per_uav\", got \"cells\""},
      {"[turbulence]\nseed = -1\n", "t.toml:16: turbulence.seed: must be an integer >= 0, got -1"},
      {"[turbulence]\nseed = 1.5\n", "t.toml:16: turbulence.seed: expected an integer, got a floating-point number"},
      {"[[gust]]\nstart_s = 1.0\namplitude_mps = [0, 3, 0]\n", "t.toml:15: gust[0].length_m: missing required key"},
      {"[[gust]]\nstart_s = -1.0\nlength_m = 100.0\namplitude_mps = [0, 3, 0]\n",
       "t.toml:16: gust[0].start_s: must be in [0, 1e5], got -1"},
      {"[safety]\nenabled = \"yes\"\n", "t.toml:16: safety.enabled: expected true or false, got a string"},
      {"[safety]\nmin_distance_m = 12.0\n",
       "t.toml:16: safety.min_distance_m: must not exceed the closest pair of slots, the leader's place and slot 1 at 10 m, "
       "got 12"},
      {"[safety]\nmethod = \"orca\"\n", "t.toml:16: safety.method: must be \"cbf\" (the only filter), got \"orca\""},
      {"[safety]\nsensing_radius_m = 5.0\n", "t.toml:16: safety.sensing_radius_m: must exceed min_distance_m = 7, got 5"},
      {"[safety]\nalpha1_per_s = 0.0\n", "t.toml:16: safety.alpha1_per_s: must be in [0.001, 100], got 0"},
      {"[controller]\nkind = \"mpc\"\n", "t.toml:16: controller.kind: must be \"sng\", \"pd_slot\" or \"consensus\", got \"mpc\""},
      {"[controller]\ngain_per_s = -0.2\n", "t.toml:16: controller.gain_per_s: must be in [1e-4, 100], got -0.2"},
      {"[controller]\nkind = \"pd_slot\"\ngain = 0.2\n", "t.toml:17: controller.gain: unknown key"},
      // An updraft beyond the glide's sink rate (about 2.4 m/s at 30.45 m/s): holding altitude needs negative thrust.
      {"[wind]\nsteady_mps = [0, 0, 3]\n",
       "t.toml:16: wind.steady_mps: no trim at V = 30.5974 m/s and gamma = -5.627 deg: the descent needs a thrust of -13.55 N "
       "(the path is steeper than the airframe's glide at this airspeed) (wind.steady_mps = [0, 0, 3] m/s makes the air "
       "velocity [30.45, 0, -3] m/s); a weaker wind or another cruise velocity may trim"},
      // A headwind that leaves too little airspeed to carry the weight names the wind.
      {"[wind]\nsteady_mps = [20.4, 0, 0]\n",
       "t.toml:16: wind.steady_mps: no level trim at V = 10.05 m/s with alpha in [-30, 30] deg: lift and the thrust's "
       "vertical part carry at most 0.6142 times the weight (840.23 N), at alpha = 30 deg (wind.steady_mps = [20.4, 0, 0] m/s "
       "makes the air velocity [10.05, 0, 0] m/s); a weaker wind or another cruise velocity may trim"},
      {"[safety]\nstall_margin_mps = 25.0\n",
       "t.toml:16: safety.stall_margin_mps: simulation.v_min_mps + stall_margin_mps = 10 + 25 m/s must be below the cruise "
       "airspeed 30.45 m/s (the filter's speed floor would rule out cruise)"},
      {"[wind]\nground_altitude_m = 499.8\n",
       "t.toml:8: uav[0].position_m: z must be above wind.ground_altitude_m + z0_m = 499.8 + 0.6096 m, got 500"},
  };
  for (const auto& [table, error] : cases) EXPECT_EQ(ErrorOf(std::string(kBase) + table), error) << table;
}

TEST(SceneFile, AnUpdraftTrimsAlongTheDescentThatHoldsAltitude) {
  // 1 m/s up at 30.45 m/s over the ground: the air velocity is [30.45, 0, -1].
  const Scenario s = ParseScene(std::string(kBase) + "[wind]\nsteady_mps = [0, 0, 1]\n", "t.toml");
  const double V = std::hypot(30.45, 1.0), gamma = std::asin(-1.0 / V);
  const Environment env{IsaDensity_kgpm3(s.altitude_m), s.gravity_mps2};
  const Trim t = SolveTrim(V, s.airframe, env, gamma);
  const UavStateRate r = Dynamics({0, 0, 500, V, gamma, 0}, {t.thrust_N, t.alpha_rad, 0.0}, s.airframe, env);
  EXPECT_NEAR(r.dV_mps2, 0.0, 1e-9);
  EXPECT_NEAR(r.dgamma_radps, 0.0, 1e-9);
  // m g sin(gamma) = 85.68 * 9.80665 * (-1 / 30.466) = -27.6 N off the level trim.
  EXPECT_NEAR(t.thrust_N - SolveTrim(V, s.airframe, env).thrust_N, -27.6, 0.5);
}

TEST(SceneFile, NoGustsAndASafetyDistanceTypedToThePrintedDigitsAreAccepted) {
  EXPECT_TRUE(ParseScene("gust = []\n" + std::string(kBase), "t.toml").atmosphere.gusts.empty());
  // The leader's place and slot 1 are sqrt(125) = 11.18033988749895 m apart; the message prints 12 digits.
  const std::string slots = Replace(kBase, "slots_m = [[10, 0, 0], [0, 10, 0]]", "slots_m = [[10, 5, 0], [-10, 5, 0]]");
  EXPECT_NO_THROW(ParseScene(slots + "[safety]\nmin_distance_m = 11.1803398875\n", "t.toml"));
  EXPECT_EQ(ErrorOf(slots + "[safety]\nmin_distance_m = 11.1804\n"),
            "t.toml:16: safety.min_distance_m: must not exceed the closest pair of slots, the leader's place and slot 1 at "
            "11.1803398875 m, got 11.1804");
}

TEST(SceneFile, AirSafetyAndControllerTablesAsDocumented) {
  const Scenario s = ParseScene(std::string(kBase) + R"([wind]
steady_mps = [0.0, 5.0, 0.0]
shear = "log"
z0_m = 0.6096
ground_altitude_m = 0.0

[turbulence]
model = "dryden"
intensity = "moderate"
field = "frozen"
seed = 1

[[gust]]
start_s = 10.0
length_m = 120.0
amplitude_mps = [0.0, 3.5, 0.0]

[safety]
enabled = true
min_distance_m = 7.0
method = "cbf"

[controller]
kind = "consensus"
gain_per_s = 0.2
)",
                                  "t.toml");
  EXPECT_EQ(s.atmosphere.wind.shear, ShearModel::kLog);
  EXPECT_EQ(s.atmosphere.wind.steady_mps, Eigen::Vector3d(0, 5, 0));
  EXPECT_EQ(s.atmosphere.turbulence.model, TurbulenceModel::kDryden);
  EXPECT_DOUBLE_EQ(s.atmosphere.turbulence.w20_mps, 30 * 1852.0 / 3600.0);
  ASSERT_EQ(s.atmosphere.gusts.size(), 1u);
  EXPECT_EQ(s.atmosphere.gusts[0].amplitude_mps, Eigen::Vector3d(0, 3.5, 0));
  EXPECT_TRUE(s.safety.enabled);
  EXPECT_EQ(s.controller.kind, ControllerKind::kConsensus);
  // Without the tables: calm air, no filter, the paper's game.
  const Scenario calm = ParseScene(kBase, "t.toml");
  EXPECT_TRUE(calm.atmosphere.calm());
  EXPECT_FALSE(calm.safety.enabled);
  EXPECT_EQ(calm.controller.kind, ControllerKind::kSng);
}

}  // namespace
}  // namespace uavform
