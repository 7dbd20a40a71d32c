#include "verify/snapshot_report.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "io/atomic_write.hpp"
#include "io/bad_input.hpp"
#include "io/read_file.hpp"
#include "verify/markup.hpp"
#include "image/png_io.hpp"

namespace uavform::verify {

using image::RgbImage;
using image::ReadPng;
using image::WritePng;
namespace {

namespace fs = std::filesystem;

std::string Fixed(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

bool HasExpected(const ImagePair& p) { return p.status != ImageStatus::kExtra; }
bool HasActual(const ImagePair& p) { return p.status != ImageStatus::kMissing; }
bool HasDiff(const ImagePair& p) { return p.status == ImageStatus::kDiffering && p.result.same_size; }
bool Failing(const ImagePair& p) { return p.status != ImageStatus::kMatching; }

// "2 of 6 images fail" / "all 6 images match".
std::string Headline(const FolderComparison& c) {
  const size_t n = c.images.size();
  if (c.ok()) return n == 1 ? "the image matches" : "all " + std::to_string(n) + " images match";
  return std::to_string(c.failing()) + " of " + std::to_string(n) + " image" + (n == 1 ? "" : "s") + " fail" +
         (c.failing() == 1 ? "s" : "");
}

std::string Img(const std::string& src, const std::string& alt, const char* cls = nullptr) {
  return "<a href=\"" + src + "\"><img" + (cls ? std::string(" class=\"") + cls + "\"" : "") + " src=\"" + src +
         "\" alt=\"" + EscapeMarkup(alt) + "\"></a>";
}
std::string ImageCell(const std::string& src, const std::string& alt, const std::string& zoom = {}) {
  return "<td>" + Img(src, alt) + (zoom.empty() ? "" : Img(zoom, "close-up of " + alt, "zoom")) + "</td>\n";
}
std::string AbsentCell(const std::string& why) { return "<td class=\"absent\">" + EscapeMarkup(why) + "</td>\n"; }

std::string Size(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

void CopyAtomically(const fs::path& from, const fs::path& to) {
  io::WriteAtomically(to, "WriteHtmlReport(" + to.string() + ")", [&](const fs::path& tmp) {
    std::error_code ec;
    fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec);
    if (ec) throw std::runtime_error("cannot copy " + from.string() + ": " + ec.message());
  });
}

}  // namespace

RowImages ReportRowImages(int row) {
  char b[32];
  std::snprintf(b, sizeof b, "images/%04d_", row);
  const std::string s = b;
  return {s + "expected.png",      s + "actual.png",      s + "diff.png",
          s + "expected_zoom.png", s + "actual_zoom.png", s + "diff_zoom.png"};
}

namespace {
// The region to enlarge, if any.
std::optional<PixelBox> Zoom(const ImagePair& p) {
  if (!HasDiff(p) || p.close_up.empty()) return std::nullopt;
  return p.close_up;
}
}  // namespace

std::string ReportHtml(const FolderComparison& c, const ReportText& text) {
  std::ostringstream h;
  h << "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n" << kReportGenerator << "\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>" << EscapeMarkup(text.title) << ": " << Headline(c) << "</title>\n"
    << "<style>\n"
       "body{font-family:system-ui,sans-serif;margin:1.5em;color:#222}\n"
       "h1{font-size:1.4em;margin:0 0 .4em}\n"
       ".summary{font-size:1.1em;font-weight:bold}\n"
       ".pass{color:#176317}.fail{color:#b00020}\n"
       ".note{background:#fff4ce;border-left:4px solid #e0a800;padding:.5em .8em;margin:.6em 0}\n"
       "table{border-collapse:collapse;width:100%;table-layout:fixed;margin-top:1em}\n"
       "th,td{border:1px solid #ccc;padding:.4em;vertical-align:top;text-align:left}\n"
       "th.name,td.name{width:15em}\n"
       "td.name div{margin-bottom:.3em}\n"
       "td img{display:block;max-width:100%;height:auto}\n"
       "td img.zoom{width:100%;image-rendering:pixelated;margin-top:.4em;outline:1px solid #999}\n"
       ".where{color:#555;font-size:.9em}\n"
       ".path{font-family:monospace;font-weight:bold;word-break:break-all}\n"
       ".status{font-weight:bold;color:#b00020}\n"
       ".absent{color:#666;font-style:italic}\n"
       "code{word-break:break-all}\n"
       "</style>\n</head>\n<body>\n";
  h << "<h1>" << EscapeMarkup(text.title) << "</h1>\n";
  h << "<p class=\"summary " << (c.ok() ? "pass" : "fail") << "\">" << Headline(c) << ": " << c.Summary() << "</p>\n";
  h << "<p>Expected: <code>" << EscapeMarkup(text.expected_label) << "</code>; actual: <code>"
    << EscapeMarkup(text.actual_label) << "</code>. Tolerance: " << EscapeMarkup(DescribeTolerance(c.tolerance))
    << ".</p>\n";
  for (const std::string& n : text.notes) h << "<div class=\"note\">" << EscapeMarkup(n) << "</div>\n";
  if (!c.ok()) {
    h << "<table>\n<thead><tr><th class=\"name\">image</th><th>expected</th><th>actual</th>"
         "<th>difference &times;10 (red: outside the tolerance)</th></tr></thead>\n<tbody>\n";
    int row = 0;
    for (const ImagePair& p : c.images) {
      if (!Failing(p)) continue;
      const RowImages img = ReportRowImages(++row);
      h << "<tr id=\"row-" << row << "\" class=\"" << ToString(p.status) << "\">\n<td class=\"name\">"
        << "<div class=\"path\">" << EscapeMarkup(p.path) << "</div><div class=\"status\">" << ToString(p.status)
        << "</div>";
      if (p.status == ImageStatus::kDiffering && p.result.same_size) {
        h << "<div>pixels within tolerance: " << Fixed("%.4f", 100.0 * p.result.pass_fraction) << " %</div>"
          << "<div>mean |diff|: " << Fixed("%.3f", p.result.mean_abs_diff) << "</div>"
          << "<div>max |diff|: " << p.result.max_abs_diff << "</div>"
          << "<div>size: " << Size(p.actual_width, p.actual_height) << "</div>";
      } else {
        h << "<div>" << EscapeMarkup(FailureReason(p, text.expected_label, text.actual_label)) << "</div>";
      }
      const std::optional<PixelBox> zoom = Zoom(p);
      if (zoom) {
        h << "<div class=\"where\">under each image, enlarged: x " << zoom->x0 << "&ndash;" << zoom->x1 << ", y " << zoom->y0
          << "&ndash;" << zoom->y1 << ", where the failing pixels are (or most of them)</div>";
      }
      h << "</td>\n";
      h << (HasExpected(p) ? ImageCell(img.expected, "expected " + p.path, zoom ? img.expected_zoom : "")
                           : AbsentCell("not in " + text.expected_label));
      h << (HasActual(p) ? ImageCell(img.actual, "actual " + p.path, zoom ? img.actual_zoom : "")
                         : AbsentCell("not in " + text.actual_label));
      h << (HasDiff(p) ? ImageCell(img.diff, "difference " + p.path, zoom ? img.diff_zoom : "")
            : p.status == ImageStatus::kDiffering ? AbsentCell("sizes differ")
                                                  : AbsentCell("-"));
      h << "</tr>\n";
    }
    h << "</tbody>\n</table>\n";
  }
  h << "</body>\n</html>\n";
  return h.str();
}

void WriteHtmlReport(const fs::path& dir, const FolderComparison& c, const ReportText& text) {
  const fs::path images = dir / "images";
  std::error_code ec;
  fs::create_directories(images, ec);
  if (ec) throw std::runtime_error("WriteHtmlReport(): cannot create " + images.string() + ": " + ec.message());
  static const std::regex kOurs(R"([0-9]{4,}_(expected|actual|diff)(_zoom)?\.png)");
  for (const auto& e : fs::directory_iterator(images, ec)) {
    if (e.is_regular_file() && std::regex_match(e.path().filename().string(), kOurs)) fs::remove(e.path(), ec);
  }
  int row = 0;
  for (const ImagePair& p : c.images) {
    if (!Failing(p)) continue;
    const RowImages img = ReportRowImages(++row);
    if (HasExpected(p)) CopyAtomically(c.expected_dir / p.path, dir / img.expected);
    if (HasActual(p)) CopyAtomically(c.actual_dir / p.path, dir / img.actual);
    if (HasDiff(p)) {
      const RgbImage actual = ReadPng(c.actual_dir / p.path), expected = ReadPng(c.expected_dir / p.path);
      const RgbImage diff = DiffImage(actual, expected, c.tolerance);
      WritePng(dir / img.diff, diff);
      if (const std::optional<PixelBox> zoom = Zoom(p)) {
        WritePng(dir / img.expected_zoom, Crop(expected, *zoom));
        WritePng(dir / img.actual_zoom, Crop(actual, *zoom));
        WritePng(dir / img.diff_zoom, Crop(diff, *zoom));
      }
    }
  }
  io::WriteFileAtomic(dir / "index.html", ReportHtml(c, text), "WriteHtmlReport()");
}

void CheckReportFolder(const std::optional<std::string>& report, const std::vector<std::string>& compared) {
  if (!report) return;
  std::error_code ec;
  const fs::path r = fs::weakly_canonical(fs::absolute(*report, ec), ec);
  for (const std::string& c : compared) {
    const fs::path d = fs::weakly_canonical(fs::absolute(c, ec), ec);
    const auto [end, _] = std::mismatch(d.begin(), d.end(), r.begin(), r.end());
    if (end == d.end()) {
      throw BadInput("--report " + *report + ": inside the compared folder " + c +
                     " (the report's images would be compared next time); give a folder elsewhere");
    }
  }
  if (!fs::exists(r, ec)) return;
  if (!fs::is_directory(r, ec)) throw BadInput("--report " + *report + ": exists and is not a folder");
  bool empty = true;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(r, ec)) empty = false;
  if (empty) return;
  // An earlier report is replaced; anything else is the user's. A FIFO as
  // index.html would block in open().
  if (const std::string why = io::WhyNotAFile(r / "index.html"); !why.empty()) {
    throw BadInput("--report " + *report + ": its index.html: " + why + "; give a new or empty folder");
  }
  std::ifstream index(r / "index.html");
  std::string head(512, '\0');
  index.read(head.data(), static_cast<std::streamsize>(head.size()));
  if (head.find(kReportGenerator) == std::string::npos) {
    throw BadInput("--report " + *report + ": the folder holds other files than a uavform report; give a new or empty folder");
  }
}

}  // namespace uavform::verify
