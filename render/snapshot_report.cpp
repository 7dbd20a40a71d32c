#include "render/snapshot_report.hpp"

#include <cstdio>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "io/atomic_write.hpp"
#include "render/png_io.hpp"

namespace uavform::render {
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

// Decodes one UTF-8 sequence at s[i]; returns its length, or 0 if invalid.
size_t Utf8Length(const std::string& s, size_t i, unsigned& cp) {
  const unsigned char c = static_cast<unsigned char>(s[i]);
  size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  cp = n == 1 ? c : n == 2 ? (c & 0x1Fu) : n == 3 ? (c & 0x0Fu) : (c & 0x07u);
  for (size_t k = 1; k < n; ++k) {
    const unsigned char d = static_cast<unsigned char>(s[i + k]);
    if ((d & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (d & 0x3Fu);
  }
  static constexpr unsigned kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

}  // namespace

std::string EscapeMarkup(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size();) {
    unsigned cp = 0;
    const size_t n = Utf8Length(s, i, cp);
    if (n == 0 || (cp < 0x20 && cp != '\t' && cp != '\n') || cp == 0x7F || cp == 0xFFFE || cp == 0xFFFF) {
      out += "\xEF\xBF\xBD";  // U+FFFD
      i += n == 0 ? 1 : n;
      continue;
    }
    switch (cp) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out.append(s, i, n);
    }
    i += n;
  }
  return out;
}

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

std::string JunitXml(const FolderComparison& c, const ReportText& text, const std::string& suite,
                     const std::optional<fs::path>& report_dir) {
  const std::string s = EscapeMarkup(suite);
  const std::string time = Fixed("%.3f", c.seconds);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x << "<testsuites name=\"" << EscapeMarkup(text.title) << "\" tests=\"" << c.images.size() << "\" failures=\""
    << c.failing() << "\" errors=\"0\" time=\"" << time << "\">\n";
  x << "  <testsuite name=\"" << s << "\" tests=\"" << c.images.size() << "\" failures=\"" << c.failing()
    << "\" errors=\"0\" skipped=\"0\" time=\"" << time << "\">\n";
  x << "    <properties>\n";
  x << "      <property name=\"expected\" value=\"" << EscapeMarkup(text.expected_label) << "\"/>\n";
  x << "      <property name=\"actual\" value=\"" << EscapeMarkup(text.actual_label) << "\"/>\n";
  x << "      <property name=\"tolerance\" value=\"" << EscapeMarkup(DescribeTolerance(c.tolerance)) << "\"/>\n";
  for (const std::string& n : text.notes) x << "      <property name=\"note\" value=\"" << EscapeMarkup(n) << "\"/>\n";
  x << "    </properties>\n";
  int row = 0;
  for (const ImagePair& p : c.images) {
    x << "    <testcase classname=\"" << s << "\" name=\"" << EscapeMarkup(p.path) << "\" time=\""
      << Fixed("%.3f", p.seconds) << "\"";
    if (!Failing(p)) {
      x << "/>\n";
      continue;
    }
    const std::string reason = FailureReason(p, text.expected_label, text.actual_label);
    x << ">\n      <failure type=\"" << ToString(p.status) << "\" message=\"" << EscapeMarkup(reason) << "\">"
      << EscapeMarkup(p.path + (p.status == ImageStatus::kDiffering ? " differs"
                                : p.status == ImageStatus::kMissing ? " is missing"
                                                                    : " is extra") +
                      ": " + reason + "\nTolerance: " +
                      DescribeTolerance(c.tolerance) + ".");
    for (const std::string& n : text.notes) x << EscapeMarkup("\nNote: " + n);
    x << "</failure>\n";
    const RowImages img = ReportRowImages(++row);
    if (report_dir) {
      const std::string& shown = HasDiff(p) ? img.diff : HasActual(p) ? img.actual : img.expected;
      x << "      <system-out>" << EscapeMarkup("[[ATTACHMENT|" + (*report_dir / shown).string() + "]]")
        << "</system-out>\n";
    }
    x << "    </testcase>\n";
  }
  x << "  </testsuite>\n</testsuites>\n";
  return x.str();
}

void WriteJunit(const fs::path& file, const FolderComparison& c, const ReportText& text, const std::string& suite,
                const std::optional<fs::path>& report_dir) {
  std::error_code ec;
  if (!file.parent_path().empty()) fs::create_directories(file.parent_path(), ec);
  if (ec) throw std::runtime_error("WriteJunit(): cannot create " + file.parent_path().string() + ": " + ec.message());
  io::WriteFileAtomic(file, JunitXml(c, text, suite, report_dir), "WriteJunit()");
}

}  // namespace uavform::render
