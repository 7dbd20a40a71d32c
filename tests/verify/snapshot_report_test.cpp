// The HTML report opened from disk in headless Chromium (DOM and pixels).
#include "verify/snapshot_report.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "chromium_test_util.hpp"
#include "folder_test_util.hpp"
#include "report_case.hpp"
#include "xml_test_util.hpp"
#include "../test_files.hpp"

namespace uavform::verify {
using ::uavform::image::RgbImage;
using ::uavform::image::ReadPng;
namespace {

namespace fs = std::filesystem;
using ::uavform::test::Slurp;
namespace ut = ::uavform::test;
using test::FlatImage;
using test::Rgb;
using test::MakeCase;
using test::Case;
using test::Text;
using test::kOddName;
using test::kTeal;
using test::kMagenta;
using test::kBlue;
using test::kOrange;
using test::kGreen;
using test::kYellow;
using test::kW;
using test::kH;

size_t CountNear(const RgbImage& img, Rgb c, int tol = 2) {
  size_t n = 0;
  for (size_t p = 0; p + 2 < img.rgb.size(); p += 3) {
    n += std::abs(img.rgb[p] - c.r) <= tol && std::abs(img.rgb[p + 1] - c.g) <= tol && std::abs(img.rgb[p + 2] - c.b) <= tol;
  }
  return n;
}

TEST(SnapshotReport, HtmlReportInChromiumShowsTheThreeImagesOfEachFailingRow) {
  ASSERT_FALSE(ut::ChromiumPath().empty()) << "chromium is not installed (scripts/setup.sh installs it)";
  const Case c = MakeCase("html");
  // An earlier report's images are removed; other files stay.
  test::Put(c.report / "images/0009_diff.png", FlatImage(4, 4, kYellow));
  std::ofstream(c.report / "images/keep.txt") << "mine\n";
  WriteHtmlReport(c.report, c.cmp, Text());
  EXPECT_FALSE(fs::exists(c.report / "images/0009_diff.png"));
  EXPECT_TRUE(fs::exists(c.report / "images/keep.txt"));
  // The report is self-contained: moved elsewhere, it still shows everything.
  const fs::path moved = c.root / "moved";
  fs::rename(c.report, moved);

  int status = 0;
  const std::string dom = ut::RunChromium(moved / "index.html", "--dump-dom", &status);
  ASSERT_EQ(status, 0) << dom;
  const ut::XmlDoc doc = ut::ParseHtml(dom);
  ASSERT_TRUE(doc);
  xmlDoc* d = doc.get();
  const auto rows = ut::Select(d, "//table/tbody/tr");
  ASSERT_EQ(rows.size(), 4u) << dom;
  const std::vector<std::string> paths = {"differ.png", "extra.png", "missing.png", kOddName};
  const std::vector<std::string> classes = {"differing", "extra", "missing", "extra"};
  const std::vector<std::vector<std::string>> srcs = {
      {"images/0001_expected.png", "images/0001_expected_zoom.png", "images/0001_actual.png",
       "images/0001_actual_zoom.png", "images/0001_diff.png", "images/0001_diff_zoom.png"},
      {"images/0002_actual.png"},
      {"images/0003_expected.png"},
      {"images/0004_actual.png"}};
  for (size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE(paths[i]);
    EXPECT_EQ(ut::Attr(rows[i], "class"), classes[i]);
    const auto path = ut::Select(d, ".//div[@class='path']", rows[i]);
    ASSERT_EQ(path.size(), 1u);
    EXPECT_EQ(ut::Text(path[0]), paths[i]);  // the odd name as text, not as markup
    std::vector<std::string> got;
    for (xmlNode* img : ut::Select(d, ".//img", rows[i])) got.push_back(ut::Attr(img, "src"));
    EXPECT_EQ(got, srcs[i]);
    for (const std::string& s : got) EXPECT_TRUE(fs::exists(moved / s)) << s;
  }
  EXPECT_TRUE(ut::Select(d, "//b").empty()) << "a file name became markup";
  EXPECT_EQ(ut::Select(d, "//div[@class='note']").size(), 1u);
  // The copies are the compared files, byte for byte; the difference marks
  // exactly the 7 500 changed pixels red.
  EXPECT_EQ(Slurp(moved / "images/0001_expected.png"), Slurp(c.a / "differ.png"));
  EXPECT_EQ(Slurp(moved / "images/0001_actual.png"), Slurp(c.b / "differ.png"));
  EXPECT_EQ(CountNear(ReadPng(moved / "images/0001_diff.png"), {255, 0, 0}, 0), 7500u);
  // The close-ups: the first 64 x 64 window inside the 100 x 75 block
  // (FailureCloseUp: the block with its margin is wider than a quarter).
  const RgbImage zoom = ReadPng(moved / "images/0001_diff_zoom.png");
  EXPECT_EQ(zoom.width, 64);
  EXPECT_EQ(zoom.height, 64);
  EXPECT_EQ(CountNear(zoom, {255, 0, 0}, 0), 4096u);
  EXPECT_EQ(CountNear(ReadPng(moved / "images/0001_actual_zoom.png"), kMagenta, 0), 4096u);
  EXPECT_EQ(CountNear(ReadPng(moved / "images/0001_expected_zoom.png"), kTeal, 0), 4096u);

  // What Chromium paints: every failing row's images, never the passing one.
  const fs::path shot = c.root / "shot.png";
  ut::RunChromium(moved / "index.html", "--screenshot=" + shot.string() + " --window-size=1400,2400", &status);
  ASSERT_EQ(status, 0);
  const RgbImage s = ReadPng(shot);
  const size_t area = kW * kH, block = 100 * 75;
  EXPECT_GE(CountNear(s, kTeal), (2 * area - block) * 9 / 10);  // expected and actual of differ.png
  EXPECT_GE(CountNear(s, kMagenta), block * 9 / 10);            // its actual
  EXPECT_GE(CountNear(s, {255, 0, 0}), block * 9 / 10);         // its difference
  EXPECT_GE(CountNear(s, kOrange), area * 9 / 10);
  EXPECT_GE(CountNear(s, kBlue), area * 9 / 10);
  EXPECT_GE(CountNear(s, kGreen), area * 9 / 10);
  EXPECT_EQ(CountNear(s, kYellow), 0u) << "a passing image is shown";
}

TEST(SnapshotReport, AllMatchingReportHasNoTable) {
  const ::uavform::test::TempDir root("html_ok");
  test::Put(root / "A/x.png", FlatImage(8, 8, kYellow));
  test::Put(root / "B/x.png", FlatImage(8, 8, kYellow));
  const FolderComparison c = CompareFolders(root / "A", root / "B", {}, 1);
  const ut::XmlDoc doc = ut::ParseHtml(ReportHtml(c, {"t", "A", "B", {}}));
  ASSERT_TRUE(doc);
  EXPECT_TRUE(ut::Select(doc.get(), "//table").empty());
  const auto summary = ut::Select(doc.get(), "//p[@class='summary pass']");
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_EQ(ut::Text(summary[0]), "the image matches: 1 image: 1 matching (1 bit-identical), 0 differing, 0 missing, 0 extra");
}

}  // namespace
}  // namespace uavform::verify
