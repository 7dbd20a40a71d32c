// verify/baseline.hpp: finding a baseline, checking against it, and an
// update that says what it changes before it changes anything.

#include "verify/baseline.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "folder_test_util.hpp"
#include "../test_files.hpp"

namespace uavform::verify {
namespace {

namespace fs = std::filesystem;
using test::FlatImage;
using test::Put;

std::string ErrorOf(const fs::path& dir, bool update) {
  try {
    FindBaseline(dir, update);
  } catch (const BadInput& e) {
    return e.what();
  }
  return "(no error)";
}

SnapshotManifest Manifest(std::vector<std::string> images) {
  SnapshotManifest m;
  m.uavform_version = "0.1.0";
  m.size = "8x8";
  m.scene = "s";
  m.images = std::move(images);
  return m;
}

TEST(Baseline, FindRefusesWhatIsNotABaseline) {
  const ::uavform::test::TempDir d("baseline_find");
  std::ofstream(d / "file") << "x";
  EXPECT_EQ(ErrorOf(d / "file", false), "--baseline " + (d / "file").string() + ": is a file, not a folder");
  EXPECT_EQ(ErrorOf(d / "none", false),
            "--baseline " + (d / "none").string() + ": no such folder; run with --update to create the baseline");
  fs::create_directories(d / "empty");
  EXPECT_EQ(ErrorOf(d / "empty", false), "--baseline " + (d / "empty").string() +
                                             ": no snapshot.json, so no baseline there yet; run with --update to create it");
  EXPECT_EQ(ErrorOf(d / "empty", true), "(no error)");
  EXPECT_EQ(ErrorOf(d / "none", true), "(no error)");
  std::ofstream(d / "empty/notes.txt") << "mine";
  EXPECT_NE(ErrorOf(d / "empty", true).find(": holds other files but no snapshot.json;"), std::string::npos);
  std::ofstream(d / "empty/snapshot.json") << "{";
  EXPECT_NE(ErrorOf(d / "empty", false).find("not a uavform snapshot.json"), std::string::npos);
}

TEST(Baseline, AnUpdateSaysWhatChangesAndThenChangesExactlyThat) {
  const ::uavform::test::TempDir d("baseline_update");
  const fs::path base = d / "base", fresh = d / "fresh";
  // The old baseline: same, moved (far), nudged (1 level: within the
  // tolerance, not identical), gone (listed, not rendered now), mine (not listed).
  for (const char* n : {"inertial/t_0.png", "inertial/t_1.png", "inertial/t_2.png", "relative/t_9.png"}) {
    Put(base / n, FlatImage(8, 8, {10, 10, 10}));
  }
  Put(base / "mine/x.png", FlatImage(8, 8, {1, 1, 1}));
  std::ofstream(base / kManifestName)
      << ManifestJson(Manifest({"inertial/t_0.png", "inertial/t_1.png", "inertial/t_2.png", "relative/t_9.png"}));
  Put(fresh / "inertial/t_0.png", FlatImage(8, 8, {10, 10, 10}));
  Put(fresh / "inertial/t_1.png", FlatImage(8, 8, {200, 10, 10}));
  Put(fresh / "inertial/t_2.png", FlatImage(8, 8, {11, 10, 10}));
  Put(fresh / "relative/t_3.png", FlatImage(8, 8, {5, 5, 5}));
  const std::vector<std::string> images = {"inertial/t_0.png", "inertial/t_1.png", "inertial/t_2.png", "relative/t_3.png"};
  const Baseline old = FindBaseline(base, true);
  ASSERT_TRUE(old.exists);
  const fs::file_time_type unchanged_mtime = fs::last_write_time(base / "inertial/t_0.png");

  const SnapshotManifest now = Manifest(images);
  // A 1-level change in one channel of every pixel: all pass, mean 1/3 <= 0.5.
  const BaselineUpdate plan = PlanUpdate(old, now, fresh, images, {}, 2);
  ASSERT_EQ(plan.images.size(), 6u);
  const std::vector<std::pair<ImageChange, std::string>> expected = {
      {ImageChange::kUnchanged, "inertial/t_0.png"}, {ImageChange::kChanged, "inertial/t_1.png"},
      {ImageChange::kChangedWithin, "inertial/t_2.png"}, {ImageChange::kAdded, "relative/t_3.png"},
      {ImageChange::kKept, "mine/x.png"}, {ImageChange::kRemoved, "relative/t_9.png"}};
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(plan.images[i].change, expected[i].first) << i;
    EXPECT_EQ(plan.images[i].path, expected[i].second) << i;
  }
  EXPECT_EQ(plan.images[1].reason.rfind("0.0000 % of pixels within tolerance", 0), 0u) << plan.images[1].reason;
  EXPECT_EQ(plan.Count(ImageChange::kChanged), 1);
  // Planning wrote nothing.
  EXPECT_TRUE(fs::exists(base / "relative/t_9.png"));
  EXPECT_FALSE(fs::exists(base / "relative/t_3.png"));

  ApplyUpdate(plan);
  EXPECT_EQ(fs::last_write_time(base / "inertial/t_0.png"), unchanged_mtime);  // left as it was
  EXPECT_EQ(image::ReadPng(base / "inertial/t_1.png").rgb[0], 200);
  EXPECT_EQ(image::ReadPng(base / "inertial/t_2.png").rgb[0], 11);
  EXPECT_TRUE(fs::exists(base / "relative/t_3.png"));
  EXPECT_FALSE(fs::exists(base / "relative/t_9.png"));
  EXPECT_TRUE(fs::exists(base / "mine/x.png"));
  EXPECT_EQ(ReadManifest(base / kManifestName).images, images);
  // And now the baseline matches this run exactly.
  const BaselineCheck c = Check(FindBaseline(base, false), now, fresh, images, {}, 1);
  EXPECT_EQ(c.comparison.matching, 4);
  EXPECT_EQ(c.comparison.extra, 0);
  EXPECT_EQ(c.comparison.missing, 1);  // mine/x.png, which the update kept
}

TEST(Baseline, AFirstUpdateAddsEveryImage) {
  const ::uavform::test::TempDir d("baseline_first");
  Put(d / "fresh/inertial/t_0.png", FlatImage(8, 8, {10, 10, 10}));
  const Baseline none = FindBaseline(d / "base", true);
  EXPECT_FALSE(none.exists);
  const BaselineUpdate plan = PlanUpdate(none, Manifest({"inertial/t_0.png"}), d / "fresh", {"inertial/t_0.png"}, {}, 1);
  ASSERT_EQ(plan.images.size(), 1u);
  EXPECT_EQ(plan.images[0].change, ImageChange::kAdded);
  EXPECT_FALSE(plan.baseline_existed);
  ApplyUpdate(plan);
  EXPECT_TRUE(FindBaseline(d / "base", false).exists);
}

}  // namespace
}  // namespace uavform::verify
