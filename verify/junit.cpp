#include "verify/junit.hpp"

#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "io/atomic_write.hpp"
#include "verify/markup.hpp"

namespace uavform::verify {
namespace {

namespace fs = std::filesystem;

std::string Seconds(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

}  // namespace

std::string JunitXml(const FolderComparison& c, const ReportText& text, const std::string& suite,
                     const std::optional<fs::path>& report_dir) {
  const std::string s = EscapeMarkup(suite);
  const std::string time = Seconds(c.seconds);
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
      << Seconds(p.seconds) << "\"";
    if (p.status == ImageStatus::kMatching) {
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
      const std::string& shown = p.status == ImageStatus::kDiffering && p.result.same_size ? img.diff
                                : p.status != ImageStatus::kMissing                        ? img.actual
                                                                                           : img.expected;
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

}  // namespace uavform::verify
