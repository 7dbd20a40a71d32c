#include "figures/figures_job.hpp"

#include <algorithm>
#include <chrono>
#include <optional>
#include <stdexcept>

#include "figures/figure_data.hpp"
#include "figures/report.hpp"
#include "io/interrupt.hpp"
#include "run/run_data.hpp"

namespace uavform::figures {

namespace fs = std::filesystem;

FiguresReport RunFiguresJob(const FiguresJob& job) {
  const auto t0 = std::chrono::steady_clock::now();
  const run::RunData run = run::LoadRunFolder(job.run_dir);
  std::optional<run::RunData> other;
  if (job.compare_dir) other = run::LoadRunFolder(*job.compare_dir);
  std::vector<Figure> figs = BuildFigures(run);
  if (other) figs = OverlayFigures(figs, BuildFigures(*other));
  const fs::path fig_dir = job.out_dir / "figures";
  std::error_code ec;
  fs::create_directories(fig_dir, ec);
  if (ec) throw std::runtime_error("cannot create output folder " + fig_dir.string() + ": " + ec.message());
  FiguresReport rep;
  // The report shows the PNGs when they were drawn, else the SVGs, else it
  // links the PDFs (a PDF cannot be an <img>).
  auto drawn = [&](Format f) { return std::find(job.formats.begin(), job.formats.end(), f) != job.formats.end(); };
  const std::string shown = drawn(Format::kPng) ? ".png" : drawn(Format::kSvg) ? ".svg" : ".pdf";
  std::vector<std::string> rel;
  for (const Figure& f : figs) {
    io::ThrowIfInterrupted();
    for (const auto& p : PlotFigure(f, fig_dir, job.formats, job.plot)) {
      rep.files.push_back(p);
      if (p.extension() == shown) rel.push_back("figures/" + p.filename().string());
    }
  }
  io::ThrowIfInterrupted();
  if (other) {
    WriteComparisonReport(run, job.run_dir, *other, *job.compare_dir, job.out_dir, rel);
    rep.files.push_back(job.out_dir / "compare.md");
    rep.files.push_back(job.out_dir / "compare.html");
  } else {
    // Stills and videos live in the run folder (render writes them there by
    // default) or in the output folder; the report links them relatively.
    auto find = [&](std::initializer_list<const char*> names) {
      std::vector<std::string> found;
      for (const char* v : names) {
        for (const fs::path& dir : {job.out_dir, job.run_dir}) {
          std::error_code e;
          if (fs::is_regular_file(dir / v, e)) {
            found.push_back(fs::relative(dir / v, job.out_dir, e).generic_string());
            break;
          }
        }
      }
      return found;
    };
    WriteReport(run, job.out_dir, rel, find({"inertial.png", "relative.png"}), find({"inertial.mp4", "relative.mp4"}));
    rep.files.push_back(job.out_dir / "report.md");
    rep.files.push_back(job.out_dir / "report.html");
  }
  rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace uavform::figures
