// `uavform figures`: the paper's plots and the report of a run.

#include "app/figures_command.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "app/cli.hpp"

namespace fs = std::filesystem;

namespace uavform::app {

figures::FiguresJob MakeFiguresJob(const std::string& formats, const std::optional<std::string>& compare) {
  figures::FiguresJob job;
  job.formats.clear();
  std::stringstream ss(formats);
  std::string f;
  while (std::getline(ss, f, ',')) {
    try {
      const figures::Format fmt = figures::ParseFormat(f);
      if (std::find(job.formats.begin(), job.formats.end(), fmt) == job.formats.end()) job.formats.push_back(fmt);
    } catch (const BadInput& e) {
      throw BadInput(std::string("--format: ") + e.what());
    }
  }
  if (job.formats.empty()) throw BadInput("--format: give at least one of png, svg, pdf");
  if (compare && !IsRunFolder(*compare)) throw BadInput(*compare + " is not a run folder (no trajectory.csv)");
  if (compare) job.compare_dir = *compare;
  return job;
}

int Figures(figures::FiguresJob job, const fs::path& run_dir, const fs::path& out_dir) {
  job.run_dir = run_dir;
  job.out_dir = out_dir;
  const figures::FiguresReport rep = figures::RunFiguresJob(job);
  std::printf("  figures      %zu files in %.1f s under %s/figures/%s\n", rep.files.size(), rep.wall_s,
              out_dir.string().c_str(), job.compare_dir ? " and compare.md, compare.html" : " and report.md, report.html");
  return 0;
}

Command AddFiguresCommand(CLI::App& app) {
  struct Args {
    std::string target, formats = "png,svg";
    std::optional<std::string> out, compare;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("figures", "Plot the paper's figures (3, 6-11) and more for a run, and write "
                                              "report.md and report.html");
  c->add_option("TARGET", a->target, "a run folder, or a scene file (simulated first)")->required();
  c->add_option("--format", a->formats, "comma-separated: png, svg, pdf")->capture_default_str();
  c->add_option("--out", a->out, "output folder. Default: the run folder");
  c->add_option("--compare", a->compare,
                "a second run folder to overlay (dashed); writes *_compare figures and compare.md/.html instead of the report");
  return {c, [a] {
            const figures::FiguresJob job = MakeFiguresJob(a->formats, a->compare);
            fs::path run_dir;
            const int code = ToRunFolder(a->target, a->out, run_dir);
            if (code != 0 && code != kExitStoppedEarly) return code;
            return Combine(code, Figures(job, run_dir, a->out ? fs::path(*a->out) : run_dir));
          }};
}

}  // namespace uavform::app
