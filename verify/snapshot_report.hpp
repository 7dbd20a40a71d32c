#pragma once
/// @file snapshot_report.hpp
/// The HTML report of a folder comparison (folder_compare.hpp), for people;
/// junit.hpp writes the same comparison for CI systems. GL-free.
///  - An HTML report: DIR/index.html with one row per failing image (its
///    path, why it fails, the figures, and the expected, actual and amplified
///    difference images, each with a close-up of where the failing pixels
///    are), passing images only counted. The images are copied
///    into DIR/images/ and referred to by relative paths, so the folder is
///    self-contained: it opens from disk or as a CI artifact, and moving it
///    moves everything. Image paths are named by row number, never by the
///    user's file names; those are escaped wherever they are shown.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "verify/folder_compare.hpp"

namespace uavform::verify {

/// Text around the table.
struct ReportText {
  std::string title;           ///< "uavform compare", "uavform snapshot paper_hexagon"
  std::string expected_label;  ///< names the expected side in reasons: "A", "the baseline"
  std::string actual_label;    ///< names the actual side: "B", "this run"
  std::vector<std::string> notes;  ///< shown above the table (a different renderer, different options)
};

/// Where failing row `row` (1-based, in path order) keeps its images, relative
/// to the report folder: images/0001_expected.png, _actual.png, _diff.png,
/// and the close-ups _expected_zoom.png, _actual_zoom.png, _diff_zoom.png.
struct RowImages {
  std::string expected, actual, diff;
  std::string expected_zoom, actual_zoom, diff_zoom;
};
RowImages ReportRowImages(int row);

/// The page (pure). Row k shows the images of ReportRowImages(k) that exist
/// for its status: no actual for a missing image, no expected for an extra
/// one, no difference for images of different sizes; close-ups of the region
/// ImagePair::close_up under each image when it is not empty.
std::string ReportHtml(const FolderComparison& c, const ReportText& text);

/// Writes dir/index.html and the images of every failing row into
/// dir/images/ (copies of the two sides, the difference from DiffImage),
/// after removing the images an earlier report left there (only files named
/// as ReportRowImages names them). Every file is written atomically. Throws
/// std::runtime_error naming the file that cannot be written or read.
void WriteHtmlReport(const std::filesystem::path& dir, const FolderComparison& c, const ReportText& text);

/// Refuses a --report folder that is, or is inside, one of the compared
/// folders (its images would be compared next time), or that exists with
/// other content than an earlier uavform report (it would be overwritten).
/// Throws BadInput (exit 2) before anything is compared or written.
void CheckReportFolder(const std::optional<std::string>& report, const std::vector<std::string>& compared);

/// The generator line at the top of every report's index.html (how a later
/// run knows a folder holds an earlier report it may replace).
inline constexpr const char* kReportGenerator = "<meta name=\"generator\" content=\"uavform image report\">";

}  // namespace uavform::verify
