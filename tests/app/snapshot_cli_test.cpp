// `uavform snapshot` run as a user would, on the paper scene's run folder at
// 320 x 180: a baseline written with --update then checked, deliberate
// changes that fail naming the images they change, a missing baseline,
// updates that say what changed, and bit-identical images across runs,
// --jobs and backends. Label: gl.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "../verify/xml_test_util.hpp"
#include "cli_util.hpp"

namespace uavform::test {
namespace {

namespace fs = std::filesystem;

bool Contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

const std::vector<std::string> kImages = {"inertial/t_0.png",  "inertial/t_30.png", "inertial/t_60.png",
                                          "relative/t_0.png",  "relative/t_30.png", "relative/t_60.png"};

class SnapshotCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const CliResult sim = Exec("simulate " + std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml --out " + run_.string());
    ASSERT_EQ(sim.status, 0) << sim.err;
  }
  // `uavform snapshot RUN --baseline DIR --size 320x180 --out root/OUT ARGS`
  CliResult Snap(const fs::path& baseline, const std::string& args = "", const std::string& out = "out") {
    return Exec("snapshot " + run_.string() + " --baseline " + baseline.string() + " --size 320x180 --out " +
                (root_ / out).string() + " " + args);
  }
  const TempDir root_{::testing::UnitTest::GetInstance()->current_test_info()->name()};
  const fs::path run_ = root_ / "run";
};

TEST_F(SnapshotCli, MissingBaselineExitsTwoSayingToRunWithUpdate) {
  const fs::path base = root_ / "base";
  CliResult r = Snap(base);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --baseline " + base.string() + ": no such folder; run with --update to create the baseline\n");
  fs::create_directories(base);
  r = Snap(base);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --baseline " + base.string() +
                       ": no snapshot.json, so no baseline there yet; run with --update to create it\n");
  EXPECT_FALSE(fs::exists(root_ / "out")) << "something was rendered";
  // A folder with other files is not overwritten by --update either.
  std::ofstream(base / "mine.txt") << "x";
  r = Snap(base, "--update");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --baseline " + base.string() +
                       ": holds other files but no snapshot.json; --update writes a baseline only into a new or empty "
                       "folder or over an earlier baseline\n");
}

TEST_F(SnapshotCli, UpdateThenSnapshotPasses) {
  const fs::path base = root_ / "base";
  CliResult r = Snap(base, "--update");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "  snapshot     6 images at t = 0, 30, 60 s, 320x180, in ")) << r.out;
  EXPECT_TRUE(Contains(r.out, "  baseline     " + base.string() + ": written, 6 images and snapshot.json\n")) << r.out;
  for (const auto& p : kImages) EXPECT_TRUE(fs::exists(base / p)) << p;
  const std::string manifest = Slurp(base / "snapshot.json");
  EXPECT_TRUE(Contains(manifest, "\"backend\": \"osmesa\"")) << manifest;
  EXPECT_TRUE(Contains(manifest, "\"size\": \"320x180\"")) << manifest;
  EXPECT_TRUE(Contains(manifest, "\"llvmpipe_threads\": \"2\"")) << manifest;
  r = Snap(base);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "  baseline     " + base.string() +
                                  ": 6 images: 6 matching (6 bit-identical), 0 differing, 0 missing, 0 extra\n"))
      << r.out;
  EXPECT_FALSE(Contains(r.out, "note")) << r.out;
}

// A snapshot without drawing options draws what the baseline's
// snapshot.json records (size, views, times, camera, trail, ...), and says
// so; an option given wins. --strict also fails when the record of the
// inputs differs though every image matches (a 2 s trail draws nothing at
// t = 0).
TEST_F(SnapshotCli, ReusesTheBaselinesOptionsAndStrictFailsOnOtherInputs) {
  const fs::path base = root_ / "base";
  const std::string target = "snapshot " + run_.string() + " --baseline " + base.string() + " --out " + (root_ / "out").string();
  CliResult r = Exec(target + " --update --size 160x90 --view relative --at 0,30 --camera top --trail 2");
  ASSERT_EQ(r.status, 0) << r.err;
  r = Exec(target);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_TRUE(Contains(r.out, "  options      as the baseline's snapshot.json records them: --size 160x90 --view relative "
                              "--camera top --background #ffffff --mesh-forward +x --mesh-up +z --msaa 4 --trail 2 "
                              "--mesh-scale 0 --stretch 0 --at 0,30\n"))
      << r.out;
  EXPECT_TRUE(Contains(r.out, ": 2 images: 2 matching (2 bit-identical), 0 differing, 0 missing, 0 extra\n")) << r.out;
  EXPECT_FALSE(Contains(r.out, "note")) << r.out;
  r = Exec(target + " --trail 0");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "  note         options differ: trail_s 2 (baseline), 0 (this run).\n")) << r.out;
  EXPECT_FALSE(Contains(r.out, "--trail 2")) << "a given option is not reused: " << r.out;

  // At t = 0 the trail draws nothing: the images match, the inputs do not.
  ASSERT_EQ(Exec(target + " --update --at 0 --trail 0").status, 0);
  r = Exec(target + " --trail 2");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(Contains(r.out, "options differ: trail_s 0 (baseline), 2 (this run).")) << r.out;
  r = Exec(target + " --trail 2 --strict");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, ": 1 image: 1 matching")) << r.out;  // the update reused 160x90, relative, top
  EXPECT_TRUE(Contains(r.out, "  strict       fails: the baseline was made from other inputs (1 note above)\n")) << r.out;
  EXPECT_EQ(Exec(target + " --strict").status, 0) << "the same inputs pass --strict";
  r = Exec(target + " --update --strict");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --strict: not with --update, which writes the baseline instead of testing it\n");
  // A colour is one whatever its case.
  EXPECT_EQ(Exec(target + " --background '#FFFFFF' --strict").status, 0);

  // A hand-edited snapshot.json: what this uavform does not take is bad
  // input naming the option, before anything is rendered.
  const std::string good = Slurp(base / "snapshot.json");
  const struct {
    std::string from, to, error;
  } edits[] = {
      {"\"msaa\": \"4\"", "\"msaa\": \"abc\"", "snapshot.json records --msaa \"abc\", not a whole number from 1 to 16; give --msaa"},
      {"\"msaa\": \"4\"", "\"msaa\": \"0\"", "snapshot.json records --msaa \"0\", not a whole number from 1 to 16; give --msaa"},
      {"\"relative\"\n  ]", "\"sideways\"\n  ]", "snapshot.json records views [sideways], not inertial, relative or both; give --view"},
      {"\"times_s\": [\n    0.0\n  ]", "\"times_s\": [\n    100.0\n  ]",
       "the baseline's snapshot.json times_s 100: outside the run (the run spans 0 to 60 s)"}};
  for (const auto& e : edits) {
    std::string text = good;
    const size_t at = text.find(e.from);
    ASSERT_NE(at, std::string::npos) << e.from << " in " << good;
    text.replace(at, e.from.size(), e.to);
    std::ofstream(base / "snapshot.json") << text;
    r = Exec(target);
    EXPECT_EQ(r.status, 2) << e.to;
    EXPECT_TRUE(Contains(r.err, e.error)) << r.err;
  }
  std::ofstream(base / "snapshot.json") << good;

  // A baseline drawn with a mesh file: the path is not recorded, so the
  // command says how to draw with it again.
  const std::string mesh = std::string(UAVFORM_SOURCE_DIR) + "/assets/cessna172_0p35.glb";
  ASSERT_EQ(Exec(target + " --update --mesh " + mesh).status, 0);
  r = Exec(target);
  EXPECT_TRUE(Contains(r.out, "  note         the baseline was drawn with the mesh cessna172_0p35.glb; give --mesh FILE to draw "
                              "with it again\n"))
      << r.out;
  EXPECT_FALSE(Contains(Exec(target + " --mesh " + mesh).out, "give --mesh"));
}

TEST_F(SnapshotCli, DeliberateChangeFailsNamingTheImagesItChanges) {
  const fs::path base = root_ / "base";
  ASSERT_EQ(Snap(base, "--update").status, 0);
  // A 2 s trail changes nothing at t = 0 (nothing flown yet) and every later image.
  const fs::path report = root_ / "report", junit = root_ / "junit.xml";
  CliResult r = Snap(base, "--trail 2 --report " + report.string() + " --junit " + junit.string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(Contains(r.out, "  note         options differ: trail_s 0 (baseline), 2 (this run).\n")) << r.out;
  EXPECT_TRUE(Contains(r.out, ": 6 images: 2 matching (2 bit-identical), 4 differing, 0 missing, 0 extra\n")) << r.out;
  std::vector<std::string> named;
  std::istringstream lines(r.out);
  for (std::string l; std::getline(lines, l);) {
    if (l.rfind("  differs  ", 0) == 0) named.push_back(l.substr(11, l.find(':') - 11));
  }
  EXPECT_EQ(named, (std::vector<std::string>{"inertial/t_30.png", "inertial/t_60.png", "relative/t_30.png",
                                              "relative/t_60.png"}));
  // The report's rows and the JUnit failures name the same four.
  const XmlDoc html = ParseHtml(Slurp(report / "index.html"));
  ASSERT_TRUE(html);
  std::vector<std::string> rows;
  for (xmlNode* n : Select(html.get(), "//tbody/tr//div[@class='path']")) rows.push_back(Text(n));
  EXPECT_EQ(rows, named);
  EXPECT_TRUE(Contains(Slurp(report / "index.html"), "options differ: trail_s 0 (baseline), 2 (this run)."));
  const XmlDoc xml = ParseXml(Slurp(junit));
  ASSERT_TRUE(xml);
  std::vector<std::string> failed;
  for (xmlNode* n : Select(xml.get(), "//testcase[failure]")) failed.push_back(Attr(n, "name"));
  EXPECT_EQ(failed, named);
  EXPECT_EQ(Select(xml.get(), "//testcase").size(), 6u);

  // A different aircraft scale changes every image.
  r = Snap(base, "--mesh-scale 5");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(Contains(r.out, "  note         options differ: mesh_scale 0 (baseline), 5 (this run).\n")) << r.out;
  EXPECT_TRUE(Contains(r.out, ": 6 images: 0 matching (0 bit-identical), 6 differing, 0 missing, 0 extra\n")) << r.out;
  // Other times: the baseline's images at 30 and 60 s are missing, 10 s is extra.
  r = Snap(base, "--at 0,10");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(Contains(r.out, "  missing  inertial/t_30.png: in the baseline, not in this run\n")) << r.out;
  EXPECT_TRUE(Contains(r.out, "  extra    relative/t_10.png: in this run, not in the baseline\n")) << r.out;
  EXPECT_TRUE(Contains(r.out, ": 8 images: 2 matching (2 bit-identical), 0 differing, 4 missing, 2 extra\n")) << r.out;
}

TEST_F(SnapshotCli, UpdateSaysWhatChanged) {
  const fs::path base = root_ / "base";
  ASSERT_EQ(Snap(base, "--update").status, 0);
  const std::string t0 = Slurp(base / "inertial/t_0.png");
  CliResult r = Snap(base, "--update --trail 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "  baseline     " + base.string() +
                                  ": updated, 0 added, 4 changed, 0 changed within the tolerance, 2 unchanged, 0 removed\n"))
      << r.out;
  EXPECT_TRUE(Contains(r.out, "  changed      inertial/t_30.png: ")) << r.out;
  EXPECT_EQ(Slurp(base / "inertial/t_0.png"), t0);
  EXPECT_EQ(Snap(base, "--trail 2").status, 0);
  EXPECT_EQ(Snap(base).status, 0) << "the baseline's trail is reused";
  EXPECT_EQ(Snap(base, "--trail 0").status, 1);
  // Fewer times: the images of the others leave the baseline.
  r = Snap(base, "--update --trail 2 --at 0,30,45");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, ": updated, 2 added, 0 changed, 0 changed within the tolerance, 4 unchanged, 2 removed\n"))
      << r.out;
  EXPECT_TRUE(Contains(r.out, "  added        inertial/t_45.png\n")) << r.out;
  EXPECT_TRUE(Contains(r.out, "  removed      relative/t_60.png\n")) << r.out;
  EXPECT_FALSE(fs::exists(base / "inertial/t_60.png"));
  EXPECT_EQ(Snap(base, "--trail 2 --at 0,30,45").status, 0);
}

TEST_F(SnapshotCli, ImagesAreBitIdenticalAcrossRunsJobsBackendsAndOtherTimes) {
  const fs::path a = root_ / "a";
  ASSERT_EQ(Snap(a, "--update", "out_a").status, 0);
  struct Variant {
    const char* name;
    std::string args;
  };
  for (const Variant& v : {Variant{"again", "--update"}, Variant{"jobs1", "--update --jobs 1"},
                           Variant{"jobs5", "--update --jobs 5"}, Variant{"egl", "--update --backend egl"}}) {
    const fs::path b = root_ / v.name;
    const CliResult r = Snap(b, v.args, std::string("out_") + v.name);
    ASSERT_EQ(r.status, 0) << v.name << r.err;
    for (const auto& p : kImages) EXPECT_EQ(Slurp(b / p), Slurp(a / p)) << v.name << " " << p;
  }
  // A still does not depend on which other times are rendered with it.
  const fs::path one = root_ / "one";
  ASSERT_EQ(Snap(one, "--update --at 30", "out_one").status, 0);
  EXPECT_EQ(Slurp(one / "inertial/t_30.png"), Slurp(a / "inertial/t_30.png"));
  EXPECT_EQ(Slurp(one / "relative/t_30.png"), Slurp(a / "relative/t_30.png"));
}

TEST_F(SnapshotCli, BadTimesAndOptionsAreBadInput) {
  const fs::path base = root_ / "base";
  ASSERT_EQ(Snap(base, "--update").status, 0);
  CliResult r = Snap(base, "--at 75");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --at 75: outside the run (the run spans 0 to 60 s)\n");
  r = Snap(base, "--at 10,10.0000001");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --at: two times round to 10 s, which names their images (times are rounded to the microsecond)\n");
  r = Snap(base, "--every 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --every: needs a time step > 0 s\n");
  r = Snap(base, "--every 0.01");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --every 0.01: 6001 times (the run spans 0 to 60 s); at most 1000\n");
  r = Snap(base, "--update --junit " + (root_ / "j.xml").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --junit: not with --update, which writes the baseline instead of testing it\n");
  EXPECT_EQ(Snap(base, "--at 0 --every 5").status, 2);
  // --every 20 over 60 s: 0, 20, 40, 60.
  r = Snap(base, "--every 20");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(Contains(r.out, "  snapshot     8 images at t = 0, 20, 40, 60 s, 320x180")) << r.out;
}

// A snapshot.json left in the output folder may list any path, such as
// "../../precious.txt": the next snapshot removes only images of its own
// folder, never a file outside it.
TEST_F(SnapshotCli, AListedImageOutsideTheFolderIsNeverRemoved) {
  const fs::path base = root_ / "base";
  ASSERT_EQ(Snap(base, "--update --at 0").status, 0);
  ASSERT_EQ(Snap(base, "--at 0").status, 0);
  std::ofstream(root_ / "precious.txt") << "precious";
  const fs::path manifest = root_ / "out" / "snapshot" / "snapshot.json";
  std::string text = Slurp(manifest);
  const size_t at = text.find("\"images\": [");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 11, "\"../../precious.txt\", \"" + (root_ / "precious.txt").string() + "\", ");
  std::ofstream(manifest) << text;
  EXPECT_EQ(Snap(base, "--at 0").status, 0);
  EXPECT_TRUE(fs::exists(root_ / "precious.txt"));
}

// --update --report both writes the report, which shows the baseline's
// images the update removes, and removes them (exit 0).
TEST_F(SnapshotCli, UpdateWithAReportShowsTheImagesItRemoves) {
  const fs::path base = root_ / "base";
  ASSERT_EQ(Snap(base, "--update --view inertial").status, 0);
  const CliResult r = Snap(base, "--update --view inertial --at 0 --report " + (root_ / "rep").string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "  removed      inertial/t_30.png")) << r.out;
  EXPECT_TRUE(fs::exists(root_ / "rep" / "index.html"));
  EXPECT_FALSE(fs::exists(base / "inertial" / "t_30.png"));
}

// A bad --at value is named as given: nan and inf are not times, "" is not
// 0, "1,,2" has an empty entry, and 1e300 is outside the run (not a number
// wrapped to -9223372036854.775808).
TEST_F(SnapshotCli, BadAtValuesAreNamedAsGiven) {
  const fs::path base = root_ / "base";
  ASSERT_EQ(Snap(base, "--update --at 0").status, 0);
  for (const std::string at : {"nan", "inf", "", "1,,2", "0,1,", "3s"}) {
    const CliResult r = Snap(base, "--at '" + at + "'");
    EXPECT_EQ(r.status, 2) << at;
    EXPECT_TRUE(Contains(r.err, "is not a time in seconds; give finite numbers separated by commas, e.g. --at 0,10,30.5")) << r.err;
  }
  const CliResult big = Snap(base, "--at 1e300");
  EXPECT_EQ(big.err, "uavform: error: --at 1e300: outside the run (the run spans 0 to 60 s)\n");
}

}  // namespace
}  // namespace uavform::test
