// The JUnit file read back by libxml2's XML parser.
#include "verify/junit.hpp"

#include <gtest/gtest.h>

#include "report_case.hpp"
#include "xml_test_util.hpp"
#include "../test_files.hpp"

namespace uavform::verify {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::Slurp;
namespace ut = ::uavform::test;
using test::Case;
using test::kOddName;
using test::MakeCase;
using test::Text;

TEST(Junit, FileParsesWithOneCasePerImageAndTheFailures) {
  const Case c = MakeCase("junit");
  const fs::path file = c.root / "out/junit.xml";
  WriteJunit(file, c.cmp, Text(), "my suite", c.report);
  const ut::XmlDoc doc = ut::ParseXml(Slurp(file));
  ASSERT_TRUE(doc) << Slurp(file);
  xmlDoc* d = doc.get();
  const auto suites = ut::Select(d, "/testsuites");
  ASSERT_EQ(suites.size(), 1u);
  EXPECT_EQ(ut::Attr(suites[0], "tests"), "5");
  EXPECT_EQ(ut::Attr(suites[0], "failures"), "4");
  const auto suite = ut::Select(d, "/testsuites/testsuite");
  ASSERT_EQ(suite.size(), 1u);
  EXPECT_EQ(ut::Attr(suite[0], "name"), "my suite");
  EXPECT_EQ(ut::Attr(suite[0], "tests"), "5");
  EXPECT_EQ(ut::Attr(suite[0], "failures"), "4");
  EXPECT_EQ(ut::Attr(suite[0], "errors"), "0");
  const auto cases = ut::Select(d, "/testsuites/testsuite/testcase");
  ASSERT_EQ(cases.size(), 5u);
  const std::vector<std::string> names = {"differ.png", "extra.png", "missing.png", kOddName, "same.png"};
  const std::vector<std::string> types = {"differing", "extra", "missing", "extra", ""};
  // 7 500 of 30 000 pixels fail by 255 + 160 + 95: mean 7500 * 510 / 90000 = 42.5.
  const std::vector<std::string> messages = {
      "75.0000 % of pixels within tolerance, mean |diff| 42.500, max |diff| 255", "in B, not in A", "in A, not in B",
      "in B, not in A", ""};
  const std::vector<std::string> attachments = {"images/0001_diff.png", "images/0002_actual.png",
                                                "images/0003_expected.png", "images/0004_actual.png", ""};
  for (size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(names[i]);
    EXPECT_EQ(ut::Attr(cases[i], "name"), names[i]);
    EXPECT_EQ(ut::Attr(cases[i], "classname"), "my suite");
    const auto failure = ut::Select(d, "failure", cases[i]);
    const auto out = ut::Select(d, "system-out", cases[i]);
    if (types[i].empty()) {
      EXPECT_TRUE(failure.empty());
      EXPECT_TRUE(out.empty());
      continue;
    }
    ASSERT_EQ(failure.size(), 1u);
    EXPECT_EQ(ut::Attr(failure[0], "type"), types[i]);
    EXPECT_EQ(ut::Attr(failure[0], "message"), messages[i]);
    EXPECT_NE(ut::Text(failure[0]).find("Note: renderer differs: gl X (A), Y (B)."), std::string::npos);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(ut::Text(out[0]), "[[ATTACHMENT|" + (c.report / attachments[i]).string() + "]]");
  }
  // Without a report there is nothing to attach.
  const ut::XmlDoc bare = ut::ParseXml(JunitXml(c.cmp, Text(), "s", std::nullopt));
  ASSERT_TRUE(bare);
  EXPECT_TRUE(ut::Select(bare.get(), "//system-out").empty());
}

}  // namespace
}  // namespace uavform::verify
