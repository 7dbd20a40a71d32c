// verify/ checks images without OpenGL: this executable links uavform_verify
// alone, and after comparing two folders of PNGs and writing a report, no
// GL, Mesa or LLVM library is mapped into it.

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "folder_test_util.hpp"
#include "verify/folder_compare.hpp"
#include "verify/junit.hpp"
#include "verify/snapshot_report.hpp"
#include "../test_files.hpp"

namespace uavform::verify {
namespace {

TEST(VerifyLayer, ComparingAndReportingMapsNoGlLibrary) {
  const ::uavform::test::TempDir d("verify_no_gl");
  test::Put(d / "A/x.png", test::FlatImage(16, 16, {1, 2, 3}));
  test::Put(d / "B/x.png", test::FlatImage(16, 16, {200, 2, 3}));
  const FolderComparison c = CompareFolders(d / "A", d / "B", {}, 2);
  ASSERT_EQ(c.differing, 1);
  const ReportText text{"t", "A", "B", {}};
  WriteHtmlReport(d / "report", c, text);
  WriteJunit(d / "junit.xml", c, text, "s", d / "report");
  std::ifstream maps("/proc/self/maps");
  std::string all, line;
  while (std::getline(maps, line)) all += line + "\n";
  ASSERT_NE(all.find("libpng"), std::string::npos) << "the check cannot see shared libraries";
  for (const char* lib : {"libGL", "libEGL", "libOSMesa", "libLLVM", "libgallium", "swrast", "libassimp", "libfreetype"}) {
    EXPECT_EQ(all.find(lib), std::string::npos) << lib << " is mapped:\n" << all;
  }
}

}  // namespace
}  // namespace uavform::verify
