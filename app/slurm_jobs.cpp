// `uavform study slurm` and `uavform render --slurm`: Slurm job scripts for
// a sharded study or render, and their submission (docs/studies.md, "Slurm").

#include "app/slurm_jobs.hpp"

#include <algorithm>
#include <cstdio>
#include <set>

#include "app/cli.hpp"
#include "io/atomic_write.hpp"
#include "run/run_data.hpp"
#include "slurm/batch_script.hpp"
#include "study/study_runner.hpp"

namespace fs = std::filesystem;

namespace uavform::app {
namespace {

using slurm::ShellQuote;

// Array tasks: --tasks, or the default capped by the work there is.
int Tasks(const SlurmArgs& a, long work, const std::string& units) {
  if (a.tasks) {
    if (*a.tasks > work) {
      throw BadInput("--tasks: " + std::to_string(*a.tasks) + " tasks for " + std::to_string(work) + " " + units +
                     ": give at most " + std::to_string(work));
    }
    return *a.tasks;
  }
  return static_cast<int>(std::min<long>(kDefaultSlurmTasks, std::max<long>(1, work)));
}

fs::path Absolute(const fs::path& p) { return fs::absolute(p).lexically_normal(); }

// The two scripts of a job: the array, then the job that runs after it.
struct JobPair {
  fs::path folder;  // the study or output folder; the scripts go into folder/slurm/
  std::string array_file, final_file;
  std::string final_role, final_what;  // "merge", "final"; what the final job does
  slurm::BatchScript array, final;
};

int WriteAndSubmit(JobPair p, const SlurmArgs& a) {
  const fs::path dir = p.folder / "slurm";
  p.array.log_dir = p.final.log_dir = dir;
  p.array.sbatch_args = p.final.sbatch_args = a.sbatch_args;
  // Both texts first: a folder the #SBATCH lines cannot name is found before anything is written.
  const std::string array_text = slurm::BatchScriptText(p.array), final_text = slurm::BatchScriptText(p.final);
  const fs::path sbatch = a.submit ? slurm::FindSbatch() : fs::path();
  if (a.submit && sbatch.empty()) {
    throw std::runtime_error("--submit needs sbatch, which is not on PATH (Slurm's client; Debian package slurm-client)");
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
  const fs::path array_path = dir / p.array_file, final_path = dir / p.final_file;
  io::WriteFileAtomic(array_path, array_text, "uavform slurm");
  io::WriteFileAtomic(final_path, final_text, "uavform slurm");
  std::printf("  scripts      %s (%d tasks)\n               %s (%s, once every task has succeeded)\n",
              array_path.c_str(), p.array.array_tasks, final_path.c_str(), p.final_what.c_str());
  if (!a.submit) {
    std::printf("  submit with  jid=$(sbatch --parsable %s) && sbatch --dependency=afterok:$jid %s\n",
                ShellQuote(array_path.string()).c_str(), ShellQuote(final_path.string()).c_str());
    std::printf("               (or add --submit)\n");
    return 0;
  }
  const std::string array_id = slurm::Submit(sbatch, array_path);
  std::printf("  array job    %s (%d tasks)\n", array_id.c_str(), p.array.array_tasks);
  std::fflush(stdout);
  std::string final_id;
  try {
    final_id = slurm::Submit(sbatch, final_path, {"--dependency=afterok:" + array_id});
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string(e.what()) + " (array job " + array_id + " is submitted: cancel it with `scancel " +
                             array_id + "`, or submit " + final_path.string() + " by hand with --dependency=afterok:" +
                             array_id + ")");
  }
  std::printf("  %-12s %s (%s, once every task of %s has succeeded)\n", (p.final_role + " job").c_str(),
              final_id.c_str(), p.final_what.c_str(), array_id.c_str());
  std::printf("  logs         %s/*.out, *.err\n", dir.c_str());
  return 0;
}

// The render options given on the command line, as `--name=value` bash
// words, except those the scripts set themselves.
std::string ForwardedRenderOptions(const CLI::App& render) {
  static const std::set<std::string> kSetHere = {"out",    "slurm",  "tasks",    "sbatch-arg", "submit",
                                                 "shard",  "resume", "video",    "no-stills",  "help"};
  std::string words;
  for (const CLI::Option* o : render.get_options()) {
    if (o->get_lnames().empty() || o->count() == 0) continue;  // positional, or not given
    const std::string name = o->get_lnames().front();
    if (kSetHere.count(name)) continue;
    if (o->get_expected_max() == 0) {  // a flag
      words += " " + ShellQuote("--" + name);
      continue;
    }
    const std::vector<std::string> values = o->reduced_results();
    if (values.empty()) continue;
    std::string value = values.back();
    if (name == "mesh") value = Absolute(value).string();  // a path: the same file from any folder
    words += " " + ShellQuote("--" + name + "=" + value);
  }
  return words;
}

}  // namespace

void AddSlurmOptions(CLI::App* c, SlurmArgs& a) {
  c->add_option("--tasks", a.tasks,
                "array tasks, one shard each (default: " + std::to_string(kDefaultSlurmTasks) +
                    ", or fewer when there is less work)")
      ->check(CLI::Range(1, 1000000));
  c->add_option("--sbatch-arg", a.sbatch_args,
                "an extra '#SBATCH ARG' line in both scripts, e.g. --sbatch-arg=--time=02:00:00 (repeatable)")
      ->expected(1)
      ->allow_extra_args(false)  // one value per --sbatch-arg: a STUDY after it stays the STUDY
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  c->add_flag("--submit", a.submit, "submit both scripts with sbatch (the second with --dependency=afterok) and print the job ids");
}

void CheckSlurmOptions(const SlurmArgs& a) {
  for (const std::string& arg : a.sbatch_args) slurm::CheckSbatchArg(arg);  // std::invalid_argument: exit 2
  if (a.submit && slurm::FindSbatch().empty()) {
    throw std::runtime_error("--submit needs sbatch, which is not on PATH (Slurm's client; Debian package slurm-client)");
  }
}

int StudyOnSlurm(const fs::path& study_file, bool shipped, const study::StudySpec& spec, const fs::path& dir_given,
                 const SlurmArgs& a, bool no_figures) {
  CheckSlurmOptions(a);
  const int n = Tasks(a, spec.variant_count(), "variants");
  const fs::path dir = Absolute(dir_given), study = shipped ? study_file : Absolute(study_file);
  std::error_code ec;
  if (fs::exists(dir / "study.resolved.json", ec)) {
    const study::StudySpec old = study::LoadStudyFolder(dir);
    if (study::StudyHash(old) != study::StudyHash(spec)) {
      throw study::StudyError(dir.string() + ": holds another study (" + old.name + ", hash " + study::StudyHash(old) +
                              "; this one is " + study::StudyHash(spec) + "): use another --out, or remove the folder");
    }
  }
  const std::string exe = ShellQuote(slurm::SelfExe().string());
  JobPair p;
  p.folder = dir;
  p.array_file = "array.sbatch";
  p.final_file = "merge.sbatch";
  p.final_role = "merge";
  p.final_what = "study merge";
  p.array.job_name = "uavform-" + spec.name;
  p.array.log_stem = "array";
  p.array.array_tasks = n;
  p.array.comment = {
      "Written by `uavform study slurm` (docs/studies.md, \"Slurm\").",
      "Task K of this array runs the study's variants with index = K (mod " + std::to_string(n) + ")",
      "on the CPUs Slurm gives it, into " + (dir / "shards").string() + "/K-of-" + std::to_string(n) + ".csv.",
      "With --resume, a task that runs again (requeued, pre-empted, resubmitted)",
      "skips the variants it finished.",
      "Then: sbatch --dependency=afterok:<this job's id> " + (dir / "slurm" / "merge.sbatch").string(),
  };
  p.array.command = exe + " study " + ShellQuote(study.string()) + " --out " + ShellQuote(dir.string()) +
                    " --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(n) + "\" --resume --jobs \"${SLURM_CPUS_PER_TASK:-1}\"";
  p.final.job_name = "uavform-" + spec.name + "-merge";
  p.final.log_stem = "merge";
  p.final.comment = {
      "Written by `uavform study slurm` (docs/studies.md, \"Slurm\").",
      "Combines every shard of the study into results.csv, timings.csv and",
      "study.json (written last, so its presence marks a finished study).",
      "Submit after the array: sbatch --dependency=afterok:<array job id> THIS_FILE",
  };
  p.final.command = exe + " study merge " + ShellQuote(dir.string()) + (no_figures ? " --no-figures" : "");
  std::printf("uavform study slurm %s: %ld variants in %d tasks (about %ld variants each) into %s\n", spec.name.c_str(),
              spec.variant_count(), n, (spec.variant_count() + n - 1) / n, dir.c_str());
  return WriteAndSubmit(std::move(p), a);
}

int RenderOnSlurm(const CLI::App& render, const render::RenderJob& job, const SlurmArgs& a) {
  CheckSlurmOptions(a);
  const run::RunData run = run::LoadRunFolder(job.run_dir);
  const int total = render::FrameCount(run.t_begin_s, run.t_end_s, job.fps);
  if (job.first_frame && (*job.first_frame < 0 || *job.first_frame >= total)) {
    throw BadInput("--frames A:B: A = " + std::to_string(*job.first_frame) + " is not a frame of this run (" +
                   std::to_string(total) + " frames: 0.." + std::to_string(total - 1) + ")");
  }
  const int first = std::clamp(job.first_frame.value_or(0), 0, total);
  const int end = std::clamp(job.end_frame.value_or(total), first, total);
  if (job.video && (first != 0 || end != total)) {
    throw BadInput("--video needs every frame: drop --frames, or encode the frames with ffmpeg");
  }
  const int n = Tasks(a, end - first, "frames");
  const fs::path run_dir = Absolute(job.run_dir), out = Absolute(job.out_dir);
  const std::string base = ShellQuote(slurm::SelfExe().string()) + " render " + ShellQuote(run_dir.string()) + " --out " +
                           ShellQuote(out.string()) + ForwardedRenderOptions(render);
  const std::string name = "uavform-render-" + (run.scene.empty() ? run_dir.filename().string() : run.scene);
  JobPair p;
  p.folder = out;
  p.array_file = "render-array.sbatch";
  p.final_file = "render-final.sbatch";
  p.final_role = "final";
  p.final_what = std::string("checks the frames") + (job.stills ? ", stills" : "") + (job.video ? ", videos" : "");
  p.array.job_name = name;
  p.array.log_stem = "render-array";
  p.array.array_tasks = n;
  p.array.comment = {
      "Written by `uavform render --slurm` (docs/rendering.md).",
      "Task K of this array renders the frames k = K (mod " + std::to_string(n) + ")",
      "into " + (out / "frames").string() + "/<view>/. With --resume, a task that runs",
      "again (requeued, pre-empted) keeps the frames already written and readable.",
      "Then: sbatch --dependency=afterok:<this job's id> " + (out / "slurm" / "render-final.sbatch").string(),
  };
  p.array.command = base + " --no-stills --resume --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(n) + "\"";
  p.final.job_name = name + "-final";
  p.final.log_stem = "render-final";
  p.final.comment = {
      "Written by `uavform render --slurm` (docs/rendering.md).",
      "Once every frame is there, the same render with --resume checks them",
      "(and renders any still missing), then the stills" + std::string(job.video ? " and the videos." : "."),
      "Submit after the array: sbatch --dependency=afterok:<array job id> THIS_FILE",
  };
  p.final.command = base + " --resume" + (job.stills ? "" : " --no-stills") + (job.video ? " --video" : "");
  std::printf("uavform render --slurm: %d frames of %zu view(s) in %d tasks into %s\n", end - first, job.views.size(), n,
              out.c_str());
  return WriteAndSubmit(std::move(p), a);
}

}  // namespace uavform::app
