// `uavform study`: sweeps and Monte Carlo over a scene (docs/studies.md).

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <thread>

#include "app/cli.hpp"
#include "app/progress.hpp"
#include "app/slurm_jobs.hpp"
#include "figures/study_report.hpp"
#include "io/data_files.hpp"
#include "io/interrupt.hpp"
#include "study/study_runner.hpp"
#include "study/variants.hpp"
#include "io/atomic_write.hpp"

namespace fs = std::filesystem;

namespace uavform::app {
namespace {

// "1 variant", "2 variants".
std::string Count(long n, const char* one, const char* many) { return std::to_string(n) + " " + (n == 1 ? one : many); }

// Whether the STUDY argument names a shipped study: no '/', no extension,
// and no file of that name here. Only a file shadows a shipped study: a
// folder of that name (often the study's own output, `--out NAME`) does not.
bool NamesAShippedStudy(const std::string& arg) {
  std::error_code ec;
  return !arg.empty() && !fs::is_regular_file(arg, ec) && arg.find('/') == std::string::npos &&
         !fs::path(arg).has_extension() && arg != "." && arg != "..";
}

// The study file of the STUDY argument: the file itself, or the shipped
// study of that name (`uavform study paper_robustness`, from any folder:
// io/data_files.hpp says where it is looked for).
fs::path StudyFileOf(const std::string& arg) {
  std::error_code ec;
  const fs::path p(arg);
  if (!fs::exists(p, ec) && p.extension() == ".toml" && !p.has_parent_path() &&
      io::LookUpDataFile(fs::path("studies") / arg)) {
    // `uavform study paper_robustness.toml` from another folder: say the name.
    throw BadInput(arg + ": no such file; the shipped study of that name is run as `uavform study " + p.stem().string() + "`");
  }
  if (!NamesAShippedStudy(arg)) return arg;
  try {
    return io::FindDataFile(fs::path("studies") / (arg + ".toml"), "shipped study");
  } catch (const BadInput& e) {
    throw BadInput("study \"" + arg + "\": no such file, and " + e.what());
  }
}

// The study of the STUDY argument. A shipped study keeps its name as its
// source (study.resolved.json, the report's command to run it again), so
// its outputs are the same wherever uavform is installed.
study::StudySpec LoadStudyArg(const std::string& arg) {
  study::StudySpec spec = study::LoadStudyFile(StudyFileOf(arg));  // StudyError before anything is written
  if (NamesAShippedStudy(arg)) spec.source = arg;
  return spec;
}

std::pair<int, int> ParseShard(const std::string& s) {
  const size_t slash = s.find('/');
  auto number = [&](const std::string& t) {
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) {
      throw BadInput("--shard: expected K/N with whole numbers 0 <= K < N, got \"" + s + "\"");
    }
    return std::stoi(t);
  };
  if (slash == std::string::npos) throw BadInput("--shard: expected K/N with whole numbers 0 <= K < N, got \"" + s + "\"");
  const int k = number(s.substr(0, slash)), n = number(s.substr(slash + 1));
  if (n < 1 || k >= n) throw BadInput("--shard: expected K/N with whole numbers 0 <= K < N, got \"" + s + "\"");
  return {k, n};
}

void PrintAggregates(const study::MergeReport& m, const fs::path& dir) {
  const study::StudyAggregates& a = m.aggregates;
  std::printf("  variants     %ld (%ld ran", a.variants, a.ran);
  for (const auto& [status, n] : a.statuses) std::printf(", %ld %s", n, status.c_str());
  std::printf(")\n");
  if (a.ran == 0) {
    std::printf("  converged    n/a: no variant ran (results.csv has each invalid variant's reason)\n");
  } else {
    std::printf("  converged    %ld of %ld (%.1f %%, 95 %% interval %.1f-%.1f %%)\n", a.converged, a.ran, 100 * a.share_converged,
                100 * a.share_converged_95.lo, 100 * a.share_converged_95.hi);
  }
  if (a.t_converged_s) {
    const auto& q = a.t_converged_s->q;
    std::printf("  t_converged  median %.2f s (5-95 %%: %.2f-%.2f s)\n", q[2], q[0], q[4]);
  }
  if (a.min_separation_m) {
    const auto& q = a.min_separation_m->q;
    std::printf("  separation   median minimum %.2f m (5 %%: %.2f m); %ld below the %.2f m wing span (%ld of them started "
                "within it)\n",
                q[2], q[0], a.below_wing_span, a.wing_span_m, a.below_wing_span - a.below_wing_span_from_outside);
  }
  std::printf("  results      %s/{results.csv, study.json, timings.csv}\n", dir.string().c_str());
  if (m.timed < m.variants) {
    std::printf("  timings      %ld of %ld variants have a wall time in timings.csv: timing lines of some shards are missing or malformed\n",
                m.timed, m.variants);
  }
}

// After a merge: the study's figures and report; with no_figures none, and
// those of an earlier merge, which would describe other results, removed.
void WriteFigures(const fs::path& dir, bool no_figures) {
  if (no_figures) {
    std::error_code ec;
    bool removed = fs::remove_all(dir / "figures", ec) > 0;
    for (const char* f : {"report.md", "report.html"}) removed = fs::remove(dir / f, ec) || removed;
    std::printf("  figures      not drawn (--no-figures)%s\n", removed ? "; the previous merge's figures and report removed" : "");
    return;
  }
  const figures::StudyFiguresReport f = figures::WriteStudyFigures(dir);
  std::printf("  figures      %zu files in %.1f s under %s/figures/\n  report       %s/report.md, report.html\n", f.files.size() - 2,
              f.wall_s, dir.string().c_str(), dir.string().c_str());
}

struct StudyArgs {
  std::string study;
  std::optional<std::string> out, shard;
  int jobs = 0;
  bool resume = false;
  bool no_figures = false;
  std::optional<long> keep;
  std::string merge_dir;
  std::optional<long> merge_keep;
  std::optional<std::string> merge_keep_by;
  bool merge_no_figures = false;
  std::string scene_dir;
  std::string scene_index_text;
  std::optional<std::string> scene_out;
  std::string slurm_study;
  std::optional<std::string> slurm_out;
  bool slurm_no_figures = false;
  SlurmArgs slurm;
};

// `study --keep 1 merge DIR`: CLI11 gives --keep to `study` and runs `study
// merge` without it. Say so instead of ignoring it.
void RefuseOptionsBeforeSubcommand(const CLI::App* study, const std::vector<const CLI::App*>& subs) {
  for (const CLI::App* sub : subs) {
    if (!sub->parsed()) continue;
    for (const char* name : {"STUDY", "--out", "--jobs", "--shard", "--resume", "--keep", "--no-figures"}) {
      if (study->get_option(name)->count() == 0) continue;
      throw BadInput(std::string(name) + " comes before `" + sub->get_name() + "`, where it belongs to `study` itself; " +
                     "give the options of `study " + sub->get_name() + "` after it (see uavform study " + sub->get_name() +
                     " --help)");
    }
  }
}

// --keep-by t_converged,w_final: names of the rankings, each once.
std::vector<std::string> ParseKeepBy(const std::string& text) {
  std::vector<std::string> out;
  for (size_t from = 0;;) {
    const size_t comma = text.find(',', from);
    const std::string v = text.substr(from, comma == std::string::npos ? std::string::npos : comma - from);
    if (!study::IsKeepByName(v)) {
      throw BadInput("--keep-by: \"" + v + "\" is not one of " + study::kKeepByChoices + " (comma-separated)");
    }
    if (std::find(out.begin(), out.end(), v) != out.end()) throw BadInput("--keep-by: \"" + v + "\" is listed twice");
    out.push_back(v);
    if (comma == std::string::npos) return out;
    from = comma + 1;
  }
}

int MergeCommand(const StudyArgs& a) {
  study::MergeOptions m;
  m.keep = a.merge_keep;
  if (a.merge_keep_by) m.keep_by = ParseKeepBy(*a.merge_keep_by);
  m.command_line = CommandLine();
  ProgressBar bar("merge " + a.merge_dir, 1.0);
  m.progress = [&bar](long merged, long variants) {
    bar.Update(variants > 0 ? static_cast<double>(merged) / variants : 1.0,
               std::to_string(merged) + "/" + std::to_string(variants) + " rows");
  };
  const study::MergeReport rep = study::MergeStudy(a.merge_dir, m);
  bar.Finish();
  PrintAggregates(rep, a.merge_dir);
  WriteFigures(a.merge_dir, a.merge_no_figures);
  return 0;
}

int SceneCommand(const StudyArgs& a) {
  const study::StudySpec spec = study::LoadStudyFolder(a.scene_dir);
  const std::string& t = a.scene_index_text;
  long index = -1;
  const auto parsed = std::from_chars(t.data(), t.data() + t.size(), index);
  if (t.empty() || parsed.ec != std::errc() || parsed.ptr != t.data() + t.size() || index < 0 || index >= spec.variant_count()) {
    throw BadInput("INDEX: the study has variants 0 to " + std::to_string(spec.variant_count() - 1) + ", not \"" + t + "\"");
  }
  const study::VariantMaker maker(spec);
  const study::Variant v = maker.Make(index);
  if (a.scene_out) {
    io::WriteFileAtomic(*a.scene_out, v.scene_toml, "study scene");
  } else {
    std::fwrite(v.scene_toml.data(), 1, v.scene_toml.size(), stdout);
  }
  if (!v.problem.empty()) std::fprintf(stderr, "uavform: variant %ld is not a scene: %s\n", v.index, v.problem.c_str());
  return 0;
}

// The run's options from the arguments; SIGINT and SIGTERM stop the study
// at the next control sample of every running variant; the rows already
// appended stay whole, and --resume goes on from them.
study::StudyRunOptions RunOptions(const StudyArgs& a, const study::StudySpec& spec) {
  study::StudyRunOptions o;
  if (a.shard) std::tie(o.shard_index, o.shard_count) = ParseShard(*a.shard);
  o.out_dir = a.out ? fs::path(*a.out) : fs::path("out") / spec.name;
  o.jobs = a.jobs;
  o.resume = a.resume;
  o.keep = a.keep;
  o.command_line = CommandLine();
  o.should_stop = [] { return io::InterruptSignal() != 0; };
  o.stop_error = [] { return std::make_exception_ptr(io::Interrupted(io::InterruptSignal())); };
  return o;
}

study::StudyRunReport RunWithProgress(const study::StudySpec& spec, study::StudyRunOptions& o) {
  ProgressBar bar("study " + spec.name, 1.0);
  const auto t0 = std::chrono::steady_clock::now();
  long first = -1;
  o.progress = [&](long done, long total) {
    if (first < 0) first = done - 1;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rate = el > 0 ? (done - first) / el : 0;
    char note[128];
    std::snprintf(note, sizeof note, "%ld/%ld variants, %.1f/s, %.0f s left", done, total, rate,
                  rate > 0 ? (total - done) / rate : 0.0);
    bar.Update(total ? static_cast<double>(done) / total : 1.0, note);
  };
  return study::RunStudy(spec, o);
}

int RunCommand(const StudyArgs& a) {
  if (a.study.empty()) throw BadInput("study: give a study file, or one of: merge, scene, slurm");
  if (a.shard) ParseShard(*a.shard);  // a bad --shard before the study is read
  const study::StudySpec spec = LoadStudyArg(a.study);
  study::StudyRunOptions o = RunOptions(a, spec);
  const long in_shard = (spec.variant_count() - o.shard_index + o.shard_count - 1) / o.shard_count;
  const long jobs = std::min<long>(o.jobs > 0 ? o.jobs : static_cast<long>(std::thread::hardware_concurrency()),
                                   std::max(1L, in_shard));
  std::printf("uavform study %s: %s (%s x %s), shard %d/%d, %s\n", spec.name.c_str(),
              Count(spec.variant_count(), "variant", "variants").c_str(), Count(spec.grid_points(), "grid point", "grid points").c_str(),
              Count(spec.samples, "sample", "samples").c_str(), o.shard_index, o.shard_count,
              Count(jobs, "thread", "threads").c_str());
  study::StudyRunReport rep = RunWithProgress(spec, o);
  std::printf("  ran          %ld variants in %.1f s (%.1f variants/s; %ld already done); thread time: simulate %.1f s, "
              "make %.2f s, write %.2f s\n",
              rep.ran, rep.wall_s, rep.wall_s > 0 ? rep.ran / rep.wall_s : 0.0, rep.skipped, rep.simulate_s, rep.make_s, rep.write_s);
  if (rep.merge) {
    PrintAggregates(*rep.merge, o.out_dir);
    WriteFigures(o.out_dir, a.no_figures);
  } else {
    std::printf("  shard        %s (merge all shards with: uavform study merge %s)\n", rep.shard_csv.string().c_str(),
                o.out_dir.string().c_str());
  }
  return 0;
}

}  // namespace

constexpr const char* kNoFiguresHelp =
    "merge into results.csv, timings.csv, study.json and runs/ only, without figures/ and the report, and remove those "
    "of an earlier merge (the figures hold 152 bytes a variant in memory; docs/studies.md, Scale)";

Command AddStudyCommand(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  CLI::App* c = app.add_subcommand("study", "Run a study: many variants of a scene (grid, random draws, clouds) on every "
                                            "core, or one shard of it; see docs/studies.md");
  c->add_option("STUDY", a->study, "study file (TOML), or the name of a shipped study (paper_robustness, ...)");
  c->add_option("--out", a->out, "study folder. Default: out/<study name>/");
  c->add_option("--jobs", a->jobs, "threads; 0 = every core")->check(CLI::Range(0, 1024))->capture_default_str();
  c->add_option("--shard", a->shard, "run only the variants with index = K (mod N), into DIR/shards/K-of-N.csv; "
                                     "combine with `study merge`");
  c->add_flag("--no-figures", a->no_figures, std::string("at the merge that ends a run without --shard: ") + kNoFiguresHelp);
  c->add_flag("--resume", a->resume, "skip variants already in results.csv or the shard file (after a kill or a time limit)");
  c->add_option("--keep", a->keep, "also write run folders DIR/runs/<index>/ of N variants of each ranking of the study's "
                                   "keep_by (default: the N slowest or failed, the N fastest, the N closest approaches)")
      ->check(CLI::Range(0L, 10000L));
  CLI::App* merge = c->add_subcommand("merge", "Combine every shard of a study folder into results.csv and study.json");
  merge->add_option("DIR", a->merge_dir, "study folder")->required();
  merge->add_option("--keep", a->merge_keep, "as for study (default: what the shards were run with)")->check(CLI::Range(0L, 10000L));
  merge->add_option("--keep-by", a->merge_keep_by, "the rankings --keep saves, comma-separated: t_converged, w_final, "
                                                  "min_separation (default: the study file's keep_by, as the last shard "
                                                  "to start recorded it)");
  merge->add_flag("--no-figures", a->merge_no_figures, kNoFiguresHelp);
  CLI::App* scene = c->add_subcommand("scene", "Write the exact scene file of one variant (simulate reproduces its row)");
  scene->add_option("DIR", a->scene_dir, "study folder")->required();
  scene->add_option("INDEX", a->scene_index_text, "variant index, 0 to the study's count - 1")->required();
  scene->add_option("--out", a->scene_out, "write it here instead of standard output");
  CLI::App* slurm = c->add_subcommand("slurm", "Write Slurm scripts for the study (a job array of shards, then the merge); "
                                                "--submit submits them; see docs/studies.md");
  slurm->add_option("STUDY", a->slurm_study, "study file (TOML), or the name of a shipped study")->required();
  slurm->add_option("--out", a->slurm_out, "study folder, on a file system every node sees. Default: out/<study name>/");
  slurm->add_flag("--no-figures", a->slurm_no_figures, "merge.sbatch merges with --no-figures: " + std::string(kNoFiguresHelp));
  AddSlurmOptions(slurm, a->slurm);
  c->require_subcommand(0, 1);

  return {c, [a, c, merge, scene, slurm] {
            RefuseOptionsBeforeSubcommand(c, {merge, scene, slurm});
            // An empty folder name would be the current folder.
            for (const auto* o : {&a->out, &a->scene_out, &a->slurm_out}) {
              if (*o && (*o)->empty()) throw BadInput("--out: the output folder must not be empty");
            }
            if (merge->parsed() && a->merge_dir.empty()) throw BadInput("study merge: DIR must not be empty");
            if (slurm->parsed()) {
              const fs::path file = StudyFileOf(a->slurm_study);
              const study::StudySpec spec = LoadStudyArg(a->slurm_study);
              const fs::path dir = a->slurm_out ? fs::path(*a->slurm_out) : fs::path("out") / spec.name;
              // The jobs run a shipped study by its name too: the binary finds it
              // beside itself on every node, and each shard records the name.
              const bool shipped = NamesAShippedStudy(a->slurm_study);
              return StudyOnSlurm(shipped ? fs::path(a->slurm_study) : file, shipped, spec, dir, a->slurm, a->slurm_no_figures);
            }
            if (merge->parsed()) return MergeCommand(*a);
            if (scene->parsed()) return SceneCommand(*a);
            return RunCommand(*a);
          }};
}

}  // namespace uavform::app
