#pragma once
// One folder comparison with a row of every status, for the report and
// JUnit tests.

#include <filesystem>
#include <string>

#include "folder_test_util.hpp"
#include "verify/folder_compare.hpp"
#include "verify/snapshot_report.hpp"
#include "../test_files.hpp"

namespace uavform::verify::test {

namespace fs = std::filesystem;

inline constexpr Rgb kTeal{0, 160, 160}, kMagenta{255, 0, 255}, kBlue{0, 0, 200}, kOrange{200, 100, 0}, kGreen{0, 200, 0},
    kYellow{255, 255, 0};
inline constexpr int kW = 200, kH = 150;
inline const std::string kOddName = "odd & <b>\"name\".png";

// Failing rows in path order: 1 differ.png (B has a 100 x 75 magenta block on
// A's teal), 2 extra.png (orange, B only), 3 missing.png (blue, A only),
// 4 the odd name (green, B only); same.png (yellow) matches.
// The folders are under root, removed with the Case.
struct Case {
  explicit Case(const std::string& name) : root(name), a(root / "A"), b(root / "B"), report(root / "report") {}
  ::uavform::test::TempDir root;
  fs::path a, b, report;
  FolderComparison cmp;
};
inline Case MakeCase(const std::string& name) {
  Case c(name);
  RgbImage changed = FlatImage(kW, kH, kTeal);
  FillRect(changed, 50, 40, 100, 75, kMagenta);
  Put(c.a / "differ.png", FlatImage(kW, kH, kTeal));
  Put(c.b / "differ.png", changed);
  Put(c.b / "extra.png", FlatImage(kW, kH, kOrange));
  Put(c.a / "missing.png", FlatImage(kW, kH, kBlue));
  Put(c.b / kOddName, FlatImage(kW, kH, kGreen));
  Put(c.a / "same.png", FlatImage(kW, kH, kYellow));
  Put(c.b / "same.png", FlatImage(kW, kH, kYellow));
  c.cmp = CompareFolders(c.a, c.b, {}, 2);
  return c;
}
inline ReportText Text() { return {"uavform compare", "A", "B", {"renderer differs: gl X (A), Y (B)."}}; }

}  // namespace uavform::verify::test
