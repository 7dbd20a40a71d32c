// `uavform compare`: two images, or two folders of images paired by relative
// path, within a tolerance.

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <thread>

#include "app/cli.hpp"
#include "app/compare_options.hpp"
#include "verify/folder_compare.hpp"
#include "verify/image_compare.hpp"
#include "image/png_io.hpp"
#include "verify/snapshot_manifest.hpp"
#include "verify/junit.hpp"
#include "verify/snapshot_report.hpp"

namespace fs = std::filesystem;

namespace uavform::app {

void AddToleranceOptions(CLI::App* c, verify::CompareTolerance& tol) {
  c->add_option("--tolerance", tol.channel_tolerance, "per-channel difference a pixel may have and still pass")
      ->check(CLI::Range(0, 255))
      ->capture_default_str();
  c->add_option("--min-pass", tol.min_pass_fraction, "fraction of pixels that must pass")
      ->check(FiniteIn(0.0, 1.0))
      ->capture_default_str();
  c->add_option("--max-mean", tol.max_mean_abs_diff, "largest mean absolute channel difference")
      ->check(FiniteIn(0.0, std::numeric_limits<double>::max()))
      ->capture_default_str();
}

int DefaultJobs() { return std::max(1u, std::thread::hardware_concurrency()); }

void WriteComparisonOutputs(const verify::FolderComparison& cmp, const verify::ReportText& text,
                            const std::optional<std::string>& report, const std::optional<std::string>& junit,
                            const std::string& suite) {
  if (report) verify::WriteHtmlReport(*report, cmp, text);
  if (junit) verify::WriteJunit(*junit, cmp, text, suite, report ? std::optional<fs::path>(*report) : std::nullopt);
}

namespace {

// The notes of two folders that both hold a snapshot.json (made by
// `uavform snapshot`); a file that cannot be read becomes a note itself.
std::vector<std::string> FolderNotes(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (!fs::exists(a / "snapshot.json", ec) || !fs::exists(b / "snapshot.json", ec)) return {};
  try {
    return verify::ManifestNotes(verify::ReadManifest(a / "snapshot.json"), verify::ReadManifest(b / "snapshot.json"),
                                 "A", "B");
  } catch (const BadInput& e) {  // an unreadable manifest is a note, not a failure
    return {e.what()};
  }
}

int CompareFiles(const std::string& a, const std::string& b, const verify::CompareTolerance& tol,
                 const std::optional<std::string>& diff) {
  // An image that cannot be read is bad input (ImageReadError, exit 2),
  // not a difference (exit 1).
  const image::RgbImage ia = image::ReadPng(a), ib = image::ReadPng(b);
  const verify::CompareResult r = verify::CompareImages(ia, ib, tol);
  std::printf("%s\n", r.Describe().c_str());
  if (diff && r.same_size) image::WritePng(*diff, verify::DiffImage(ia, ib, tol));
  return r.match ? 0 : 1;
}

}  // namespace

Command AddCompareCommand(CLI::App& app) {
  struct Args {
    std::string a, b;
    std::optional<std::string> diff, report, junit;
    int jobs = DefaultJobs();
    verify::CompareTolerance tol;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "compare",
      "Compare two PNGs, or two folders of PNGs paired by relative path, with a tolerance; exit 0 if all match, 1 if "
      "any differs or is missing, 2 if an input cannot be read");
  c->add_option("A", a->a, "expected image or folder (the baseline)")->required();
  c->add_option("B", a->b, "actual image or folder")->required();
  AddToleranceOptions(c, a->tol);
  c->add_option("--diff", a->diff, "two files: write an amplified difference image here");
  c->add_option("--jobs", a->jobs, "two folders: images read and compared in parallel (default: the number of CPUs)")
      ->check(CLI::Range(1, 256));
  c->add_option("--report", a->report, "two folders: write DIR/index.html showing every failing image");
  c->add_option("--junit", a->junit, "two folders: write a JUnit XML file, one test case per image");
  return {c, [a] {
            std::error_code ec;
            const bool dir_a = fs::is_directory(a->a, ec), dir_b = fs::is_directory(a->b, ec);
            if (dir_a != dir_b) {
              throw BadInput(std::string("compare: ") + (dir_a ? "A (" + a->a + ")" : "B (" + a->b + ")") +
                             " is a folder and " + (dir_a ? "B (" + a->b + ")" : "A (" + a->a + ")") +
                             " is not; give two PNG files or two folders");
            }
            if (!dir_a) {
              if (a->report || a->junit) throw BadInput("--report and --junit need two folders; for two files use --diff");
              return CompareFiles(a->a, a->b, a->tol, a->diff);
            }
            if (a->diff) throw BadInput("--diff needs two files; for two folders use --report DIR");
            verify::CheckReportFolder(a->report, {a->a, a->b});
            const verify::FolderComparison cmp = verify::CompareFolders(a->a, a->b, a->tol, a->jobs);
            if (cmp.images.empty()) throw BadInput("compare: no PNG files in A (" + a->a + ") or B (" + a->b + ")");
            verify::ReportText text{"uavform compare", a->a, a->b, FolderNotes(a->a, a->b)};
            for (const std::string& n : text.notes) std::printf("note: %s\n", n.c_str());
            for (const std::string& line : cmp.FailureLines(a->a, a->b)) std::printf("%s\n", line.c_str());
            std::printf("%s\n", cmp.Summary().c_str());
            WriteComparisonOutputs(cmp, text, a->report, a->junit, a->a);
            if (a->report) std::printf("report: %s\n", (fs::path(*a->report) / "index.html").string().c_str());
            if (a->junit) std::printf("junit: %s\n", a->junit->c_str());
            return cmp.ok() ? 0 : 1;
          }};
}

}  // namespace uavform::app
