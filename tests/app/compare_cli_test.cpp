// `uavform compare` on folders, run as a user would: exit codes, every line
// of output word for word, the report and the JUnit file. Label: render
// (GL-free).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "../verify/folder_test_util.hpp"
#include "../verify/xml_test_util.hpp"
#include "cli_util.hpp"

namespace uavform::test {
namespace {

namespace fs = std::filesystem;
using verify::test::FillRect;
using verify::test::FlatImage;
using verify::test::Put;

// A: same.png, differ.png, missing.png, sub/deep.png; B: same.png,
// differ.png (a 10 x 10 magenta block on the 64 x 48 teal), extra.png, sub/deep.png.
struct Folders {
  explicit Folders(const std::string& name) : root(name), a(root / "A"), b(root / "B") {}
  TempDir root;
  fs::path a, b;
};
Folders Make(const std::string& name) {
  Folders f(name);
  const image::RgbImage teal = FlatImage(64, 48, {0, 160, 160});
  image::RgbImage changed = teal;
  FillRect(changed, 5, 5, 10, 10, {255, 0, 255});
  Put(f.a / "same.png", teal);
  Put(f.b / "same.png", teal);
  Put(f.a / "differ.png", teal);
  Put(f.b / "differ.png", changed);
  Put(f.a / "missing.png", FlatImage(8, 8, {0, 0, 200}));
  Put(f.b / "extra.png", FlatImage(8, 8, {200, 100, 0}));
  Put(f.a / "sub/deep.png", FlatImage(8, 8, {1, 2, 3}));
  Put(f.b / "sub/deep.png", FlatImage(8, 8, {1, 2, 3}));
  return f;
}

TEST(CompareCli, FoldersWithMissingExtraDifferingAndMatchingImages) {
  const Folders f = Make("cmp_outcomes");
  const std::string A = f.a.string(), B = f.b.string();
  const CliResult r = Exec("compare " + A + " " + B);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, "differs  differ.png: 96.7448 % of pixels within tolerance, mean |diff| 5.534, max |diff| 255\n"
                   "extra    extra.png: in " + B + ", not in " + A + "\n"
                   "missing  missing.png: in " + A + ", not in " + B + "\n"
                   "5 images: 2 matching (2 bit-identical), 1 differing, 1 missing, 1 extra\n");
  // The same with one thread or several.
  for (const char* jobs : {"1", "3"}) EXPECT_EQ(Exec("compare --jobs " + std::string(jobs) + " " + A + " " + B).out, r.out);
  // A looser tolerance lets differ.png pass; missing and extra still fail.
  const CliResult loose = Exec("compare " + A + " " + B + " --min-pass 0.9 --max-mean 6");
  EXPECT_EQ(loose.status, 1);
  EXPECT_EQ(loose.out, "extra    extra.png: in " + B + ", not in " + A + "\n"
                       "missing  missing.png: in " + A + ", not in " + B + "\n"
                       "5 images: 3 matching (2 bit-identical), 0 differing, 1 missing, 1 extra\n");
}

// A threshold that is not a finite number in its range is bad input for
// compare and snapshot alike: exit 2, one line naming the option, never a
// MISMATCH (NaN compares false with everything) or a 300-digit bound.
TEST(CompareCli, NonFiniteThresholdsAreBadInput) {
  const Folders f = Make("cmp_nan");
  const std::string A = f.a.string();
  const struct {
    const char* option;
    const char* value;
    const char* range;
  } cases[] = {{"--min-pass", "nan", "in [0, 1]"},  {"--min-pass", "inf", "in [0, 1]"},
               {"--min-pass", "-inf", "in [0, 1]"}, {"--max-mean", "nan", ">= 0"},
               {"--max-mean", "inf", ">= 0"},       {"--max-mean", "-nan", ">= 0"},
               {"--min-pass", "0x1p-1", "in [0, 1]"}, {"--max-mean", "0x10", ">= 0"},
               {"--min-pass", "1e-400", "in [0, 1]"}, {"--max-mean", "1e400", ">= 0"},
               {"--min-pass", "' 0.5'", "in [0, 1]"}};
  for (const auto& c : cases) {
    std::string shown = c.value;
    if (shown.front() == '\'') shown = shown.substr(1, shown.size() - 2);  // the shell's quotes
    const std::string want = std::string("uavform: error: ") + c.option + ": must be a finite number " + c.range + ", got " +
                             shown + " (see uavform --help)\n";
    const CliResult cmp = Exec("compare " + A + "/same.png " + A + "/same.png " + c.option + " " + c.value);
    EXPECT_EQ(cmp.status, 2) << c.option << " " << c.value << ": " << cmp.out;
    EXPECT_EQ(cmp.err, want);
    EXPECT_EQ(cmp.out, "");
    const CliResult snap = Exec("snapshot " + A + " --baseline " + A + " " + c.option + " " + c.value);
    EXPECT_EQ(snap.status, 2) << c.option << " " << c.value << ": " << snap.out;
    EXPECT_EQ(snap.err, want);
  }
}

TEST(CompareCli, MatchingFoldersExitZero) {
  const Folders f = Make("cmp_match");
  const CliResult r = Exec("compare " + f.a.string() + " " + f.a.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "4 images: 4 matching (4 bit-identical), 0 differing, 0 missing, 0 extra\n");
}

// Two folders are compared as folders, not read as PNG files.
TEST(CompareCli, TwoFoldersAreComparedAsFolders) {
  const Folders f = Make("cmp_two_folders");
  const CliResult r = Exec("compare " + f.b.string() + " " + f.b.string());
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, "4 images: 4 matching (4 bit-identical), 0 differing, 0 missing, 0 extra\n");
}

TEST(CompareCli, ReportAndJunitFiles) {
  const Folders f = Make("cmp_report");
  const fs::path report = f.root / "report", junit = f.root / "ci/junit.xml";
  const CliResult r = Exec("compare " + f.a.string() + " " + f.b.string() + " --report " + report.string() +
                           " --junit " + junit.string());
  EXPECT_EQ(r.status, 1) << r.err;
  const std::string tail = "report: " + (report / "index.html").string() + "\njunit: " + junit.string() + "\n";
  ASSERT_GE(r.out.size(), tail.size());
  EXPECT_EQ(r.out.substr(r.out.size() - tail.size()), tail);
  const XmlDoc html = ParseHtml(Slurp(report / "index.html"));
  ASSERT_TRUE(html);
  const auto rows = Select(html.get(), "//tbody/tr");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(Attr(rows[0], "class"), "differing");
  EXPECT_EQ(Select(html.get(), ".//img", rows[0]).size(), 3u);
  const XmlDoc xml = ParseXml(Slurp(junit));
  ASSERT_TRUE(xml);
  EXPECT_EQ(Select(xml.get(), "//testcase").size(), 5u);
  EXPECT_EQ(Select(xml.get(), "//testcase/failure").size(), 3u);
  EXPECT_EQ(Attr(Select(xml.get(), "/testsuites/testsuite")[0], "name"), f.a.string());
}

TEST(CompareCli, AFolderWhereAFileIsExpectedIsNamedAsSuch) {
  const Folders f = Make("cmp_kinds");
  const std::string A = f.a.string(), file = (f.a / "same.png").string();
  CliResult r = Exec("compare " + A + " " + file);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: compare: A (" + A + ") is a folder and B (" + file +
                       ") is not; give two PNG files or two folders\n");
  r = Exec("compare " + file + " " + A);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: compare: B (" + A + ") is a folder and A (" + file +
                       ") is not; give two PNG files or two folders\n");
  r = Exec("compare " + A + " " + f.b.string() + " --diff " + (f.root / "d.png").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --diff needs two files; for two folders use --report DIR\n");
  r = Exec("compare " + file + " " + file + " --report " + (f.root / "rep").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --report and --junit need two folders; for two files use --diff\n");
  EXPECT_FALSE(fs::exists(f.root / "rep"));
  EXPECT_FALSE(fs::exists(f.root / "d.png"));
}

TEST(CompareCli, UnreadableImageInAFolderIsBadInputAndWritesNothing) {
  const Folders f = Make("cmp_unreadable");
  std::ofstream(f.b / "sub/deep.png") << "not a png";
  const CliResult r = Exec("compare " + f.a.string() + " " + f.b.string() + " --report " + (f.root / "rep").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: ReadPng(" + (f.b / "sub/deep.png").string() + "): libpng: Not a PNG file\n");
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(f.root / "rep"));
}

TEST(CompareCli, FoldersWithoutImagesAreBadInput) {
  const TempDir root("cmp_empty");
  fs::create_directories(root / "A");
  fs::create_directories(root / "B");
  const CliResult r = Exec("compare " + (root / "A").string() + " " + (root / "B").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: compare: no PNG files in A (" + (root / "A").string() + ") or B (" +
                       (root / "B").string() + ")\n");
}

// --report writes only into a new or empty folder, or one holding an
// earlier report: never over another folder's index.html (or files named
// like its images), and never inside a compared folder, whose images the
// next compare would read.
TEST(CompareCli, ReportIntoAnotherFolderIsRefused) {
  const Folders f = Make("cmp_report_guard");
  const fs::path site = f.root / "mysite";
  fs::create_directories(site);
  std::ofstream(site / "index.html") << "<h1>my site</h1>";
  CliResult r = Exec("compare " + f.a.string() + " " + f.b.string() + " --report " + site.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --report " + site.string() +
                       ": the folder holds other files than a uavform report; give a new or empty folder\n");
  EXPECT_EQ(Slurp(site / "index.html"), "<h1>my site</h1>");
  r = Exec("compare " + f.a.string() + " " + f.b.string() + " --report " + (f.a / "rep").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --report " + (f.a / "rep").string() + ": inside the compared folder " + f.a.string() +
                       " (the report's images would be compared next time); give a folder elsewhere\n");
  // A report folder is replaced by the next report.
  const fs::path rep = f.root / "rep";
  EXPECT_EQ(Exec("compare " + f.a.string() + " " + f.b.string() + " --report " + rep.string()).status, 1);
  EXPECT_EQ(Exec("compare " + f.a.string() + " " + f.b.string() + " --report " + rep.string()).status, 1);
  // A FIFO as the folder's index.html is refused unread (opened, it would
  // block compare in open()).
  const fs::path piped = f.root / "piped";
  fs::create_directories(piped);
  CliResult p;
  {
    FifoThatUnblocks fifo(piped / "index.html");
    ASSERT_TRUE(fifo.ok());
    p = Exec("compare " + f.a.string() + " " + f.b.string() + " --report " + piped.string());
  }
  EXPECT_EQ(p.status, 2);
  EXPECT_EQ(p.err, "uavform: error: --report " + piped.string() +
                       ": its index.html: it is not a regular file (a FIFO, socket or device); give a new or empty folder\n");
}

}  // namespace
}  // namespace uavform::test
