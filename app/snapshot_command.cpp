// `uavform snapshot`: stills of a run at chosen simulated times, compared
// with a baseline folder (or, with --update, written into it).

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <unistd.h>

#include <set>

#include "app/cli.hpp"
#include "app/compare_options.hpp"
#include "app/render_options.hpp"
#include "app/still_times.hpp"
#include "io/atomic_write.hpp"
#include "verify/folder_compare.hpp"
#include "render/render_job.hpp"
#include "verify/baseline.hpp"
#include "verify/snapshot_manifest.hpp"
#include "verify/snapshot_report.hpp"
#include "render/text.hpp"
#include "run/run_data.hpp"
#include "uavform_version.hpp"

namespace fs = std::filesystem;

namespace uavform::app {
namespace {

constexpr size_t kMaxTimes = 1000;

struct SnapshotArgs {
  RenderArgs render;
  std::string target, baseline;
  std::optional<std::string> at;  ///< --at as given: comma-separated seconds
  std::optional<double> every;
  bool update = false;
  bool strict = false;  ///< fail when the baseline's record of the inputs differs from this run's
  std::optional<std::string> report, junit, out;
  int jobs = DefaultJobs();
  verify::CompareTolerance tol;
  std::set<std::string> given;  ///< the drawing and time options given on the command line
  bool at_from_baseline = false;  ///< at holds the baseline's recorded times
};

// The drawing options and times a baseline's snapshot.json records, which a
// snapshot reuses unless they are given (options a.given holds): size,
// views, times, camera, msaa, trail, background, mesh scale, stretch and
// the mesh's axes. Returns the reused ones as command-line text.
std::string ReuseRecorded(const verify::SnapshotManifest& m, SnapshotArgs& a) {
  std::string reused;
  auto reuse = [&](const char* option, std::string& into, const std::string& recorded) {
    if (a.given.count(option) || recorded.empty()) return;
    into = recorded;
    reused += std::string(reused.empty() ? "" : " ") + option + " " + recorded;
  };
  auto recorded = [&](const std::string& key) {
    for (const auto& [k, v] : m.options) {
      if (k == key) return v;
    }
    return std::string();
  };
  reuse("--size", a.render.size, m.size);
  std::string views;
  for (const std::string& v : m.views) views += (views.empty() ? "" : ",") + v;
  if (!a.given.count("--view")) {
    if (views == "inertial,relative") {
      views = "both";
    } else if (views != "inertial" && views != "relative") {
      throw BadInput("--baseline " + a.baseline + ": snapshot.json records views [" + views +
                     "], not inertial, relative or both; give --view");
    }
  }
  reuse("--view", a.render.view, views);
  reuse("--camera", a.render.camera, recorded("camera"));
  reuse("--background", a.render.background, recorded("background"));
  reuse("--mesh-forward", a.render.mesh_forward, recorded("mesh_forward"));
  reuse("--mesh-up", a.render.mesh_up, recorded("mesh_up"));
  std::string msaa = std::to_string(a.render.msaa), trail = FormatNumber(a.render.trail_s);
  std::string mesh_scale = FormatNumber(a.render.mesh_scale), stretch = FormatNumber(a.render.stretch);
  reuse("--msaa", msaa, recorded("msaa"));
  reuse("--trail", trail, recorded("trail_s"));
  reuse("--mesh-scale", mesh_scale, recorded("mesh_scale"));
  reuse("--stretch", stretch, recorded("stretch"));
  // The recorded numbers as the options would take them: bad text is the baseline's fault.
  auto number = [&](const char* option, const std::string& text, double& into) {
    const std::optional<double> v = ParseFiniteDecimal(text);
    if (!v || *v < 0) {
      throw BadInput("--baseline " + a.baseline + ": snapshot.json records " + option + " \"" + text +
                     "\", which is not a number >= 0; give " + option);
    }
    into = *v;
  };
  if (msaa.empty() || msaa.find_first_not_of("0123456789") != std::string::npos || msaa.size() > 2 ||
      std::stoi(msaa) < 1 || std::stoi(msaa) > 16) {
    throw BadInput("--baseline " + a.baseline + ": snapshot.json records --msaa \"" + msaa +
                   "\", not a whole number from 1 to 16; give --msaa");
  }
  a.render.msaa = std::stoi(msaa);
  number("--trail", trail, a.render.trail_s);
  number("--mesh-scale", mesh_scale, a.render.mesh_scale);
  number("--stretch", stretch, a.render.stretch);
  if (!a.given.count("--at") && !a.given.count("--every") && !m.times_s.empty()) {
    std::string at;
    for (double t : m.times_s) at += (at.empty() ? "" : ",") + verify::FormatSnapshotTime(t);
    a.at = at;
    a.at_from_baseline = true;
    reused += std::string(reused.empty() ? "" : " ") + "--at " + at;
  }
  return reused;
}

// The times of the stills: --at, --every, or the run's start, middle and end.
std::vector<double> ChooseTimes(const SnapshotArgs& a, const run::RunData& run) {
  const double t0 = run.t_begin_s, t1 = run.t_end_s;
  if (a.at) return TimesInRun(a.at_from_baseline ? "the baseline's snapshot.json times_s" : "--at", *a.at, t0, t1);
  std::vector<double> times;
  if (a.every) {
    const double n = std::floor((t1 - t0) / *a.every + 1e-9) + 1;
    if (n > kMaxTimes) {
      throw BadInput("--every " + verify::FormatSnapshotTime(*a.every) + ": " + std::to_string(static_cast<long long>(n)) +
                     " times (the run spans " + verify::FormatSnapshotTime(t0) + " to " + verify::FormatSnapshotTime(t1) +
                     " s); at most " + std::to_string(kMaxTimes));
    }
    for (int k = 0; k < static_cast<int>(n); ++k) times.push_back(t0 + k * *a.every);
  } else {
    times = {t0, 0.5 * (t0 + t1), t1};
  }
  // The name is the time: render exactly the time the name states.
  std::vector<double> out;
  for (double t : times) {
    const double named = std::stod(verify::FormatSnapshotTime(t));
    if (std::find(out.begin(), out.end(), named) == out.end()) out.push_back(named);
  }
  return out;
}

std::string Lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string ImageName(render::View v, double t_s) {
  return std::string(render::ToString(v)) + "/t_" + verify::FormatSnapshotTime(t_s) + ".png";
}

std::string HashOrWhy(const fs::path& f) {
  try {
    return verify::FileFnv1a64(f);
  } catch (const std::exception&) {
    return "(unreadable)";
  }
}

// The variables Mesa reads that can change what llvmpipe draws (LP_PERF,
// LP_NATIVE_VECTOR_WIDTH, GALLIUM_DRIVER, MESA_GL_VERSION_OVERRIDE, ...),
// sorted, but LP_NUM_THREADS, which is recorded on its own.
std::string MesaEnvironment() {
  std::vector<std::string> vars;
  for (char** e = environ; *e; ++e) {
    const std::string v = *e;
    for (const char* prefix : {"LP_", "GALLIUM_", "MESA_", "LIBGL_", "DRAW_"}) {
      if (v.rfind(prefix, 0) == 0 && v.rfind("LP_NUM_THREADS=", 0) != 0) vars.push_back(v);
    }
  }
  std::sort(vars.begin(), vars.end());
  std::string s;
  for (const auto& v : vars) s += (s.empty() ? "" : " ") + v;
  return s;
}

verify::SnapshotManifest MakeManifest(const SnapshotArgs& a, const render::RenderJob& job, const run::RunData& run,
                                      const fs::path& run_dir, const render::RenderReport& rep,
                                      const std::vector<double>& times, const std::vector<std::string>& images) {
  verify::SnapshotManifest m;
  m.uavform_version = kUavformVersion;
  m.renderer.backend = render::ToString(rep.backend);
  m.renderer.gl = rep.gl_description;
  std::tie(m.renderer.mesa_version, m.renderer.llvm_version) = verify::MesaAndLlvmVersions(rep.gl_description);
  const char* threads = std::getenv("LP_NUM_THREADS");
  m.renderer.llvmpipe_threads = threads ? threads : "";
  m.renderer.environment = MesaEnvironment();
  m.renderer.freetype_version = render::FreeTypeVersion();
  m.renderer.font = render::DefaultFontPath().string();
  m.renderer.font_fnv1a64 = HashOrWhy(render::DefaultFontPath());
  m.size = std::to_string(job.options.width) + "x" + std::to_string(job.options.height);
  for (render::View v : job.views) m.views.push_back(render::ToString(v));
  m.times_s = times;
  m.options = {{"camera", a.render.camera},
               {"msaa", std::to_string(a.render.msaa)},
               {"trail_s", FormatNumber(a.render.trail_s)},
               {"background", Lowercase(a.render.background)},
               {"mesh_scale", FormatNumber(a.render.mesh_scale)},
               {"stretch", FormatNumber(a.render.stretch)},
               {"mesh", job.mesh_path.empty() ? "(shipped) " + render::ShippedMeshName() : job.mesh_path.filename().string()},
               {"mesh_fnv1a64", job.mesh_path.empty() ? verify::Fnv1a64(render::ShippedMeshBytes()) : HashOrWhy(job.mesh_path)},
               {"mesh_forward", a.render.mesh_forward},
               {"mesh_up", a.render.mesh_up}};
  m.scene = run.scene;
  m.trajectory_fnv1a64 = HashOrWhy(run_dir / "trajectory.csv");
  m.images = images;
  return m;
}

// Prints what an update changed, as Update made it.
void PrintUpdate(const verify::BaselineUpdate& u, const std::string& baseline) {
  using verify::ImageChange;
  if (!u.baseline_existed) {
    std::printf("  baseline     %s: written, %zu images and snapshot.json\n", baseline.c_str(), u.images.size());
    return;
  }
  std::printf("  baseline     %s: updated, %d added, %d changed, %d changed within the tolerance, %d unchanged, %d removed\n",
              baseline.c_str(), u.Count(ImageChange::kAdded), u.Count(ImageChange::kChanged),
              u.Count(ImageChange::kChangedWithin), u.Count(ImageChange::kUnchanged), u.Count(ImageChange::kRemoved));
  // Images rendered now first, then those of the old baseline that were not.
  for (const verify::ImageUpdate& i : u.images) {
    const char* p = i.path.c_str();
    switch (i.change) {
      case ImageChange::kAdded: std::printf("  added        %s\n", p); break;
      case ImageChange::kChanged: std::printf("  changed      %s: %s\n", p, i.reason.c_str()); break;
      case ImageChange::kChangedWithin: std::printf("  changed      %s: within the tolerance: %s\n", p, i.reason.c_str()); break;
      case ImageChange::kRemoved: std::printf("  removed      %s\n", p); break;
      case ImageChange::kKept: std::printf("  kept         %s: not rendered now, and not listed in the old snapshot.json\n", p); break;
      case ImageChange::kUnchanged: break;
    }
  }
}

// --update: the new images replace the baseline's; says what changed.
int Update(const SnapshotArgs& a, const verify::Baseline& old, const verify::SnapshotManifest& now, const fs::path& fresh,
           const std::vector<std::string>& images) {
  const verify::BaselineUpdate plan = verify::PlanUpdate(old, now, fresh, images, a.tol, a.jobs);
  for (const std::string& n : plan.notes) std::printf("  note         %s\n", n.c_str());
  // The report shows the baseline before the update: it is written before
  // the baseline's images are replaced or removed.
  if (a.report && old.exists) {
    const verify::ReportText text{"uavform snapshot --update " + now.scene, "the baseline before the update", "this run",
                                  plan.notes};
    WriteComparisonOutputs(plan.before, text, a.report, std::nullopt, a.baseline);
  }
  verify::ApplyUpdate(plan);
  PrintUpdate(plan, a.baseline);
  if (a.report && old.exists) std::printf("  report       %s\n", (fs::path(*a.report) / "index.html").string().c_str());
  return 0;
}

// The baseline compared with this run's images.
int Check(const SnapshotArgs& a, const verify::Baseline& base, const verify::SnapshotManifest& now, const fs::path& fresh,
          const std::vector<std::string>& images) {
  const verify::BaselineCheck c = verify::Check(base, now, fresh, images, a.tol, a.jobs);
  const verify::ReportText text{"uavform snapshot " + now.scene, "the baseline", "this run", c.notes};
  for (const std::string& n : text.notes) std::printf("  note         %s\n", n.c_str());
  std::printf("  baseline     %s: %s\n", a.baseline.c_str(), c.comparison.Summary().c_str());
  const bool strict_fails = a.strict && !c.notes.empty();
  if (strict_fails) {
    std::printf("  strict       fails: the baseline was made from other inputs (%zu note%s above)\n", c.notes.size(),
                c.notes.size() == 1 ? "" : "s");
  }
  for (const std::string& l : c.comparison.FailureLines(text.expected_label, text.actual_label)) std::printf("  %s\n", l.c_str());
  WriteComparisonOutputs(c.comparison, text, a.report, a.junit, a.baseline);
  if (a.report) std::printf("  report       %s\n", (fs::path(*a.report) / "index.html").string().c_str());
  if (a.junit) std::printf("  junit        %s\n", a.junit->c_str());
  return c.comparison.ok() && !strict_fails ? 0 : 1;
}

int Snapshot(SnapshotArgs a) {
  // Every option and the baseline are checked before a scene is simulated.
  render::RenderJob job = MakeJob(a.render);
  if (a.every && !(std::isfinite(*a.every) && *a.every > 0)) throw BadInput("--every: needs a time step > 0 s");
  if (a.at) ParseTimes("--at", *a.at);  // the syntax, before anything is simulated
  if (a.update && a.junit) throw BadInput("--junit: not with --update, which writes the baseline instead of testing it");
  if (a.update && a.strict) throw BadInput("--strict: not with --update, which writes the baseline instead of testing it");
  const verify::Baseline base = verify::FindBaseline(a.baseline, a.update);
  std::string reused;
  if (base.exists) {
    // What the baseline was drawn with, unless given now (then checked as given).
    reused = ReuseRecorded(base.manifest, a);
    try {
      job = MakeJob(a.render);
    } catch (const BadInput& e) {
      throw BadInput("--baseline " + a.baseline + ": snapshot.json records options this uavform does not take: " + e.what());
    }
    if (!reused.empty()) std::printf("  options      as the baseline's snapshot.json records them: %s\n", reused.c_str());
    for (const auto& [k, v] : base.manifest.options) {
      // A mesh is recorded by name and hash, not by path: say how to use it again.
      if (k == "mesh" && v.rfind("(shipped)", 0) != 0 && !a.given.count("--mesh")) {
        std::printf("  note         the baseline was drawn with the mesh %s; give --mesh FILE to draw with it again\n", v.c_str());
      }
    }
  }
  verify::CheckReportFolder(a.report, {a.baseline});
  ProbeBackend(job);
  fs::path run_dir;
  const int code = ToRunFolder(a.target, a.out, run_dir);
  if (code != 0 && code != kExitStoppedEarly) return code;
  const run::RunData run = run::LoadRunFolder(run_dir);
  const std::vector<double> times = ChooseTimes(a, run);

  const fs::path fresh = (a.out ? fs::path(*a.out) : run_dir) / "snapshot";
  std::error_code ec;
  if (fs::weakly_canonical(fresh, ec) == fs::weakly_canonical(a.baseline, ec)) {
    throw BadInput("--baseline " + a.baseline + ": is where this run's images go; keep the baseline in another folder");
  }
  std::vector<render::StillRequest> stills;
  std::vector<std::string> images;
  for (render::View v : job.views) {
    for (double t : times) {
      images.push_back(ImageName(v, t));
      stills.push_back({v, t, fresh / images.back()});
    }
  }
  verify::RemoveListedImages(fresh, images);
  job.png = {6, image::PngFilter::kAdaptive};  // baselines are committed: small files (zlib 6, adaptive filters)
  job.encoder_threads = a.jobs;
  const render::RenderReport rep = render::RenderStillsAt(job, run, stills);
  const verify::SnapshotManifest now = MakeManifest(a, job, run, run_dir, rep, times, images);
  io::WriteFileAtomic(fresh / verify::kManifestName, verify::ManifestJson(now), "snapshot");

  std::string at;
  for (double t : times) at += (at.empty() ? "" : ", ") + verify::FormatSnapshotTime(t);
  std::printf("  snapshot     %d image%s at t = %s s, %s, in %.2f s: %s/<view>/t_<time>.png\n", rep.frames, rep.frames == 1 ? "" : "s", at.c_str(),
              now.size.c_str(), rep.wall_s, fresh.string().c_str());
  std::printf("               %s via %s; %d sample%s per pixel (--msaa %d)\n", rep.gl_description.c_str(),
              render::ToString(rep.backend), rep.msaa_samples, rep.msaa_samples == 1 ? "" : "s", job.options.msaa_samples);
  return Combine(code, a.update ? Update(a, base, now, fresh, images) : Check(a, base, now, fresh, images));
}

}  // namespace

Command AddSnapshotCommand(CLI::App& app) {
  auto a = std::make_shared<SnapshotArgs>();
  CLI::App* c = app.add_subcommand(
      "snapshot",
      "Render stills of a run (or a scene, simulated first) at chosen times and compare them with a baseline folder; "
      "exit 0 if all match, 1 if any differs or is missing, 2 for bad input or a missing baseline");
  c->add_option("TARGET", a->target, "a run folder holding trajectory.csv, or a scene file")->required();
  c->add_option("--baseline", a->baseline, "the baseline folder: <view>/t_<time>.png and snapshot.json")->required();
  CLI::Option* at = c->add_option("--at", a->at, "simulated times in seconds, comma-separated (default: the run's start, middle and end)");
  CLI::Option* every = c->add_option("--every", a->every, "a still every S simulated seconds from the run's start");
  at->excludes(every);
  c->add_flag("--update", a->update, "write (or replace) the baseline instead of comparing, and say what changed");
  c->add_flag("--strict", a->strict, "also fail (exit 1) when the baseline's snapshot.json records other inputs: renderer, "
                                     "options, scene or trajectory, uavform version");
  c->add_option("--report", a->report, "write DIR/index.html showing every failing image");
  c->add_option("--junit", a->junit, "write a JUnit XML file, one test case per image");
  c->add_option("--out", a->out,
                "output folder: the run folder of a scene and snapshot/ with this run's images. Default: the run folder "
                "(for a scene: out/<scene name>/)");
  c->add_option("--jobs", a->jobs, "PNG encoding and comparison threads (default: the number of CPUs)")->check(CLI::Range(1, 256));
  AddToleranceOptions(c, a->tol);
  AddDrawOptions(c, a->render, "image size WxH in pixels");
  return {c, [a, c] {
            for (const char* o : {"--size", "--view", "--camera", "--background", "--mesh-forward", "--mesh-up", "--msaa", "--trail",
                                  "--mesh-scale", "--stretch", "--at", "--every", "--mesh"}) {
              if (c->count(o) > 0) a->given.insert(o);
            }
            return Snapshot(*a);
          }};
}

}  // namespace uavform::app
