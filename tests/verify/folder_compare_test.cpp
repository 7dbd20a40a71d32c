// Folder comparison: pairing by relative path, the four outcomes, counts and
// messages word for word, independence from the thread count. Label: render.
#include "verify/folder_compare.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>

#include "folder_test_util.hpp"
#include "../test_files.hpp"

namespace uavform::verify {
using ::uavform::image::RgbImage;
using ::uavform::image::ReadPng;
namespace {

namespace fs = std::filesystem;
using test::FlatImage;
using test::Rgb;

// A: same.png, differ.png, missing.png, sub/deep.png, .hidden.png, notes.txt
// B: same.png, differ.png, extra.png,   sub/deep.png, .git/x.png
// differ.png: B has a 10 x 10 magenta block on A's 64 x 48 teal.
// The folders are under root, removed with the Folders.
struct Folders {
  explicit Folders(const std::string& name) : root(name), a(root / "A"), b(root / "B") {}
  ::uavform::test::TempDir root;
  fs::path a, b;
};
Folders MakeFolders(const std::string& name) {
  Folders f(name);
  const RgbImage teal = FlatImage(64, 48, {0, 160, 160});
  RgbImage changed = teal;
  test::FillRect(changed, 5, 5, 10, 10, {255, 0, 255});
  test::Put(f.a / "same.png", teal);
  test::Put(f.b / "same.png", teal);
  test::Put(f.a / "differ.png", teal);
  test::Put(f.b / "differ.png", changed);
  test::Put(f.a / "missing.png", FlatImage(8, 8, {0, 0, 200}));
  test::Put(f.b / "extra.png", FlatImage(8, 8, {200, 100, 0}));
  fs::create_directories(f.a / "sub");
  fs::create_directories(f.b / "sub");
  test::Put(f.a / "sub/deep.png", FlatImage(8, 8, {1, 2, 3}));
  test::Put(f.b / "sub/deep.png", FlatImage(8, 8, {1, 2, 3}));
  test::Put(f.a / ".hidden.png", FlatImage(8, 8, {9, 9, 9}));
  fs::create_directories(f.b / ".git");
  test::Put(f.b / ".git/x.png", FlatImage(8, 8, {9, 9, 9}));
  std::ofstream(f.a / "notes.txt") << "not an image\n";
  return f;
}

TEST(FolderCompare, ListsPngFilesRecursivelySkippingHiddenNames) {
  const Folders f = MakeFolders("list");
  EXPECT_EQ(ListPngFiles(f.a), (std::vector<std::string>{"differ.png", "missing.png", "same.png", "sub/deep.png"}));
  EXPECT_EQ(ListPngFiles(f.b), (std::vector<std::string>{"differ.png", "extra.png", "same.png", "sub/deep.png"}));
}

TEST(FolderCompare, MissingExtraDifferingAndMatchingWithCountsAndMessages) {
  const Folders f = MakeFolders("outcomes");
  const FolderComparison c = CompareFolders(f.a, f.b, {}, 2);
  ASSERT_EQ(c.images.size(), 5u);
  EXPECT_EQ(c.images[0].path, "differ.png");
  EXPECT_EQ(c.images[0].status, ImageStatus::kDiffering);
  EXPECT_EQ(c.images[1].status, ImageStatus::kExtra);
  EXPECT_EQ(c.images[2].status, ImageStatus::kMissing);
  EXPECT_EQ(c.images[3].status, ImageStatus::kMatching);
  EXPECT_EQ(c.images[4].status, ImageStatus::kMatching);
  EXPECT_EQ(c.matching, 2);
  EXPECT_EQ(c.identical, 2);
  EXPECT_EQ(c.differing, 1);
  EXPECT_EQ(c.missing, 1);
  EXPECT_EQ(c.extra, 1);
  EXPECT_FALSE(c.ok());
  // By hand: 100 of 3072 pixels fail; each changed pixel differs by
  // 255 + 160 + 95 = 510 over three channels: mean 100 * 510 / 9216.
  EXPECT_NEAR(c.images[0].result.pass_fraction, 1.0 - 100.0 / 3072.0, 1e-12);
  EXPECT_NEAR(c.images[0].result.mean_abs_diff, 100.0 * 510.0 / 9216.0, 1e-12);
  EXPECT_EQ(c.images[0].result.max_abs_diff, 255);
  EXPECT_EQ(c.Summary(), "5 images: 2 matching (2 bit-identical), 1 differing, 1 missing, 1 extra");
  EXPECT_EQ(c.FailureLines("A", "B"),
            (std::vector<std::string>{
                "differs  differ.png: 96.7448 % of pixels within tolerance, mean |diff| 5.534, max |diff| 255",
                "extra    extra.png: in B, not in A", "missing  missing.png: in A, not in B"}));
}

TEST(FolderCompare, AllMatchingIsOk) {
  const ::uavform::test::TempDir root("allmatch");
  test::Put(root / "A/x.png", FlatImage(8, 8, {10, 10, 10}));
  test::Put(root / "B/x.png", FlatImage(8, 8, {12, 10, 10}));  // within 3 levels, mean 2/3 > 0.5: fails
  test::Put(root / "A/y.png", FlatImage(8, 8, {10, 10, 10}));
  test::Put(root / "B/y.png", FlatImage(8, 8, {10, 10, 10}));
  FolderComparison c = CompareFolders(root / "A", root / "B", {}, 1);
  EXPECT_EQ(c.differing, 1);
  CompareTolerance loose;
  loose.max_mean_abs_diff = 1.0;
  c = CompareFolders(root / "A", root / "B", loose, 1);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.Summary(), "2 images: 2 matching (1 bit-identical), 0 differing, 0 missing, 0 extra");
  EXPECT_TRUE(c.FailureLines("A", "B").empty());
}

TEST(FolderCompare, ImagesOfAnotherSizeDifferAndSaySo) {
  const ::uavform::test::TempDir root("size");
  test::Put(root / "A/x.png", FlatImage(64, 48, {10, 10, 10}));
  test::Put(root / "B/x.png", FlatImage(32, 24, {10, 10, 10}));
  const FolderComparison c = CompareFolders(root / "A", root / "B", {}, 1);
  EXPECT_EQ(c.differing, 1);
  EXPECT_EQ(c.FailureLines("A", "B"), (std::vector<std::string>{"differs  x.png: 64x48 in A, 32x24 in B"}));
}

TEST(FolderCompare, ResultDoesNotDependOnTheNumberOfThreads) {
  const ::uavform::test::TempDir root("jobs");
  for (int i = 0; i < 23; ++i) {
    const std::string n = "img_" + std::to_string(i) + ".png";
    test::Put(root / "A" / n, FlatImage(16, 16, {uint8_t(i), 0, 0}));
    test::Put(root / "B" / n, FlatImage(16, 16, {uint8_t(i % 3 == 0 ? i + 9 : i), 0, 0}));
  }
  const FolderComparison one = CompareFolders(root / "A", root / "B", {}, 1);
  for (int jobs : {2, 4, 64}) {
    const FolderComparison many = CompareFolders(root / "A", root / "B", {}, jobs);
    EXPECT_EQ(many.Summary(), one.Summary()) << jobs;
    EXPECT_EQ(many.FailureLines("A", "B"), one.FailureLines("A", "B")) << jobs;
  }
  EXPECT_EQ(one.differing, 8);  // i = 0, 3, ..., 21
}

TEST(FolderCompare, UnreadableImageOrFolderNamesTheFile) {
  const ::uavform::test::TempDir root("unreadable");
  test::Put(root / "A/a.png", FlatImage(8, 8, {1, 1, 1}));
  test::Put(root / "B/a.png", FlatImage(8, 8, {1, 1, 1}));
  for (const char* n : {"b.png", "c.png"}) {
    test::Put(root / "A" / n, FlatImage(8, 8, {1, 1, 1}));
    std::ofstream(root / "B" / n) << "not a png";
  }
  for (int jobs : {1, 3}) {
    try {
      CompareFolders(root / "A", root / "B", {}, jobs);
      ADD_FAILURE() << "no error";
    } catch (const ImageReadError& e) {
      // The first unreadable file in path order, whatever the scheduling.
      EXPECT_EQ(std::string(e.what()), "ReadPng(" + (root / "B/b.png").string() + "): libpng: Not a PNG file") << jobs;
    }
  }
  try {
    ListPngFiles(root / "A/a.png");
    ADD_FAILURE() << "no error";
  } catch (const ImageReadError& e) {
    EXPECT_EQ(std::string(e.what()), (root / "A/a.png").string() + ": is a file, not a folder");
  }
  try {
    ListPngFiles(root / "nowhere");
    ADD_FAILURE() << "no error";
  } catch (const ImageReadError& e) {
    EXPECT_EQ(std::string(e.what()), (root / "nowhere").string() + ": no such folder");
  }
}

// A PNG name that is not a file (B/d.png a folder) is read and refused,
// named as what it is, not reported as "missing in B".
TEST(FolderCompare, APngNameThatIsNotAFileIsReadAndRefused) {
  const ::uavform::test::TempDir root("not_a_file");
  test::Put(root / "A/d.png", FlatImage(8, 8, {1, 1, 1}));
  fs::create_directories(root / "B/d.png");
  for (const auto& [a, b] : {std::pair{"A", "B"}, std::pair{"B", "A"}}) {
    try {
      CompareFolders(root / a, root / b, {}, 1);
      ADD_FAILURE() << "no error";
    } catch (const ImageReadError& e) {
      EXPECT_EQ(std::string(e.what()), "ReadPng(" + (root / "B/d.png").string() + "): cannot read: it is a folder, not a file");
    }
  }
  // A FIFO named like an image is listed, so that reading it says what it is.
  ASSERT_EQ(::mkfifo((root / "B/f.png").c_str(), 0600), 0);
  EXPECT_EQ(ListPngFiles(root / "B"), (std::vector<std::string>{"f.png"}));
  // Links are listed under their own names: a link to a PNG elsewhere is not
  // its target's path ("extra ../store/shot.png", "missing x.png"), and a
  // link to a sibling is listed once.
  test::Put(root / "store/shot.png", FlatImage(8, 8, {1, 1, 1}));
  test::Put(root / "L/a.png", FlatImage(8, 8, {1, 1, 1}));
  fs::create_symlink("../store/shot.png", root / "L/x.png");
  fs::create_symlink("a.png", root / "L/b.png");
  EXPECT_EQ(ListPngFiles(root / "L"), (std::vector<std::string>{"a.png", "b.png", "x.png"}));
  // Folders named *.png on both sides are searched as folders.
  test::Put(root / "C/shots.png/a.png", FlatImage(8, 8, {1, 1, 1}));
  test::Put(root / "D/shots.png/a.png", FlatImage(8, 8, {1, 1, 1}));
  EXPECT_EQ(CompareFolders(root / "C", root / "D", {}, 1).Summary(),
            "1 image: 1 matching (1 bit-identical), 0 differing, 0 missing, 0 extra");
}

}  // namespace
}  // namespace uavform::verify
