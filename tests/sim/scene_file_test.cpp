#include "sim/scene_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

std::string ErrorOf(const std::string& text) {
  try {
    ParseScene(text, "t.toml");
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
  EXPECT_EQ(ErrorOf(Replace(kBase, "mass_kg = 85.68", "mass_kg = -3")), "t.toml:3: airframe.mass_kg: must be positive, got -3");
}

TEST(SceneFile, FewerSlotsThanFollowers) {
  EXPECT_EQ(ErrorOf(Replace(kBase, "[[10, 0, 0], [0, 10, 0]]", "[[10, 0, 0]]")),
            "t.toml:5: formation.slots_m: has 1 slots for 2 followers; every follower needs a slot");
}

TEST(SceneFile, DuplicateIds) {
  EXPECT_EQ(ErrorOf(Replace(kBase, "id = \"c\"", "id = \"a\"")),
            "t.toml:13: uav[2].id: duplicate id \"a\" (first used on line 7)");
}

TEST(SceneFile, UnreadableFile) {
  const fs::path missing = fs::temp_directory_path() / "uavform_no_such_scene.toml";
  fs::remove(missing);
  try {
    LoadSceneFile(missing);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), missing.string() + ": cannot read scene file: No such file or directory");
    EXPECT_EQ(e.line(), 0);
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

}  // namespace
}  // namespace uavform
