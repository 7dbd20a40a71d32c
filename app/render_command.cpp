// `uavform render` and `uavform run`: frames, stills and videos of a run.

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>

#include "app/cli.hpp"
#include "app/figures_command.hpp"
#include "io/read_file.hpp"
#include "app/progress.hpp"
#include "app/render_options.hpp"
#include "app/slurm_jobs.hpp"
#include "app/still_times.hpp"
#include "run/run_data.hpp"
#include "verify/snapshot_manifest.hpp"
#include "render/mesh.hpp"
#include "render/render_job.hpp"

namespace fs = std::filesystem;

namespace uavform::app {

std::optional<double> ParseFiniteDecimal(std::string_view text) {
  double v = 0;
  const char* first = text.data();
  const auto [end, ec] = std::from_chars(first, first + text.size(), v, std::chars_format::general);
  if (ec != std::errc() || end != first + text.size() || text.empty() || !std::isfinite(v)) return std::nullopt;
  return v;
}

CLI::Validator FiniteIn(double lo, double hi) {
  char range[64];
  if (hi == std::numeric_limits<double>::max()) {
    std::snprintf(range, sizeof range, ">= %g", lo);
  } else {
    std::snprintf(range, sizeof range, "in [%g, %g]", lo, hi);
  }
  const std::string in = range;
  return CLI::Validator(
      [lo, hi, in](std::string& text) -> std::string {
        // One that underflows or overflows (1e-400, 1e400) is out of range too.
        const std::optional<double> v = ParseFiniteDecimal(text);
        if (v && *v >= lo && *v <= hi) return {};
        return "must be a finite number " + in + ", got " + text;
      },
      in);
}

namespace {

const CLI::Validator kFiniteNonNegative = FiniteIn(0.0, std::numeric_limits<double>::max());

// A whole number 0..INT_MAX written as decimal digits only (no sign, no
// space), or nothing when empty_ok and the text is empty.
std::optional<std::optional<int>> WholeNumber(std::string_view text, bool empty_ok) {
  if (text.empty()) return empty_ok ? std::optional<std::optional<int>>(std::optional<int>()) : std::nullopt;
  if (text.find_first_not_of("0123456789") != std::string_view::npos) return std::nullopt;
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;  // too large for an int
  return std::optional<int>(v);
}

// Two whole numbers separated by sep, each parsed strictly; nullopt if the
// text is anything else.
std::optional<std::pair<std::optional<int>, std::optional<int>>> ParsePair(const std::string& s, char sep, bool empty_ok) {
  const size_t p = s.find(sep);
  if (p == std::string::npos) return std::nullopt;
  const auto a = WholeNumber(std::string_view(s).substr(0, p), empty_ok);
  const auto b = WholeNumber(std::string_view(s).substr(p + 1), empty_ok);
  if (!a || !b) return std::nullopt;
  return std::make_pair(*a, *b);
}

bool IsAxis(const std::string& s) {
  return s.size() == 2 && (s[0] == '+' || s[0] == '-') && (s[1] == 'x' || s[1] == 'y' || s[1] == 'z');
}

}  // namespace

void AddDrawOptions(CLI::App* c, RenderArgs& a, const std::string& size_help) {
  c->add_option("--view", a.view, "inertial, relative or both")->check(CLI::IsMember({"inertial", "relative", "both"}))->capture_default_str();
  c->add_option("--size", a.size, size_help)->capture_default_str();
  c->add_option("--backend", a.backend, "OpenGL backend: auto (osmesa if present, else egl), osmesa or egl")->check(CLI::IsMember({"auto", "osmesa", "egl"}))->capture_default_str();
  c->add_option("--mesh", a.mesh, "aircraft mesh, any format assimp reads (default: the shipped Cessna 172, "
                                  "assets/cessna172_0p35.glb, compiled in)");
  c->add_option("--mesh-forward", a.mesh_forward, "the mesh file's nose axis: +x -x +y -y +z -z")->capture_default_str();
  c->add_option("--mesh-up", a.mesh_up, "the mesh file's up axis, at right angles to --mesh-forward")->capture_default_str();
  c->add_option("--camera", a.camera, "auto, chase, top or side")->check(CLI::IsMember({"auto", "chase", "top", "side"}))->capture_default_str();
  c->add_option("--msaa", a.msaa, "samples per pixel; 1 = no anti-aliasing (clamped to GL_MAX_SAMPLES, 4 on llvmpipe; the count used is printed)")->check(CLI::Range(1, 16))->capture_default_str();
  c->add_option("--trail", a.trail_s, "trail length in seconds; 0 = the whole flight so far")->check(kFiniteNonNegative)->capture_default_str();
  c->add_option("--background", a.background, "background colour #rrggbb")->capture_default_str();
  c->add_option("--mesh-scale", a.mesh_scale, "aircraft visibility scale; 0 = automatic (shown on the image)")->check(kFiniteNonNegative)->capture_default_str();
  c->add_option("--stretch", a.stretch, "cross-track and vertical stretch, shown on the image; 0 = automatic (inertial view only), 1 = true aspect")->check(kFiniteNonNegative)->capture_default_str();
}

void AddRenderOptions(CLI::App* c, RenderArgs& a, bool full) {
  AddDrawOptions(c, a, "frame size WxH in pixels, 16..8192 each, even with --video (stills are 1.5x)");
  c->add_option("--fps", a.fps, "frames per simulated second, 0.1..240")->check(FiniteIn(0.1, 240.0))->capture_default_str();
  if (full) {
    c->add_option("--frames", a.frames, "render frames A:B only (half-open, 0-based, A < B; either end may be empty)");
    c->add_option("--shard", a.shard, "render every N-th frame starting at K (K/N, 0 <= K < N), for splitting a render across jobs");
    c->add_flag("--resume", a.resume, "keep the frames already written and readable (a PNG of the frame size); render the others");
  }
  if (full) {
    c->add_flag("--video", a.video, "also encode OUT/<view>.mp4 (H.264, ffmpeg); needs every frame and an even --size");
  } else {
    c->add_flag("--no-video", a.no_video, "skip the videos OUT/<view>.mp4 (they need ffmpeg and an even --size)");
  }
  c->add_flag("--no-stills", a.no_stills, "skip the final stills");
  c->add_option("--threads", a.threads, "PNG encoder threads")->check(CLI::Range(1, 64))->capture_default_str();
  c->add_option("--png-level", a.zlib_level, "zlib level of frames, 0-9")->check(CLI::Range(0, 9))->capture_default_str();
}

// Checks the render options and turns them into a job; the caller sets the
// run and output folders once the run exists. Every check that does not need
// the run is here, so that a bad option is found before a scene is simulated.
void ProbeBackend(const render::RenderJob& job) { (void)render::CreateGlContext(job.backend); }

render::RenderJob MakeJob(const RenderArgs& a) {
  render::RenderJob j;
  if (a.view == "inertial") j.views = {render::View::kInertial};
  if (a.view == "relative") j.views = {render::View::kRelative};
  const auto size = ParsePair(a.size, 'x', false);
  if (!size || *size->first < 16 || *size->second < 16 || *size->first > 8192 || *size->second > 8192) {
    throw BadInput("--size: expected WxH, whole numbers from 16 to 8192, got \"" + a.size + "\"");
  }
  const int w = *size->first, h = *size->second;
  if (a.video && (w % 2 != 0 || h % 2 != 0)) {
    throw BadInput(a.video_by_default
                       ? "--size: the videos (H.264, 4:2:0) need an even width and height, got " + a.size + " (or give --no-video)"
                       : "--size: --video (H.264, 4:2:0) needs an even width and height, got " + a.size);
  }
  if (a.video && render::FfmpegPath().empty()) {
    throw std::runtime_error("--video needs ffmpeg, which is not on PATH (Debian package: ffmpeg)");
  }
  j.options.width = w;
  j.options.height = h;
  j.options.msaa_samples = a.msaa;
  j.options.trail_s = a.trail_s;
  j.options.camera = render::ParseCamera(a.camera);
  j.options.mesh_scale = a.mesh_scale;
  j.options.stretch = a.stretch;
  if (a.background.size() != 7 || a.background[0] != '#' ||
      a.background.find_first_not_of("0123456789abcdefABCDEF", 1) != std::string::npos) {
    throw BadInput("--background: expected #rrggbb with six hex digits, got \"" + a.background + "\"");
  }
  const unsigned long rgb = std::stoul(a.background.substr(1), nullptr, 16);
  j.options.background = {((rgb >> 16) & 255) / 255.0f, ((rgb >> 8) & 255) / 255.0f, (rgb & 255) / 255.0f};
  j.fps = a.fps;
  if (a.frames) {
    const auto f = ParsePair(*a.frames, ':', true);
    const int first = f ? f->first.value_or(0) : 0;
    if (!f || (f->second && *f->second <= first)) {
      throw BadInput("--frames: expected A:B, whole numbers 0 <= A < B (either may be empty), got \"" + *a.frames + "\"");
    }
    j.first_frame = f->first;
    j.end_frame = f->second;
  }
  if (a.shard) {
    const auto k = ParsePair(*a.shard, '/', false);
    if (!k || *k->first >= *k->second) {
      throw BadInput("--shard: expected K/N, whole numbers 0 <= K < N, got \"" + *a.shard + "\"");
    }
    j.shard_index = *k->first;
    j.shard_count = *k->second;
  }
  j.video = a.video;
  j.resume = a.resume;
  const bool every_frame = j.first_frame.value_or(0) == 0 && !j.end_frame && j.shard_count == 1;
  if (j.video && !every_frame) throw BadInput("--video needs every frame: drop --frames A:B (or make it 0:) and --shard");
  j.stills = !a.no_stills;
  j.backend = render::ParseBackend(a.backend);
  for (const auto& [option, axis] : {std::pair{"--mesh-forward", &a.mesh_forward}, std::pair{"--mesh-up", &a.mesh_up}}) {
    if (!IsAxis(*axis)) throw BadInput(std::string(option) + ": expected one of +x, -x, +y, -y, +z, -z, got \"" + *axis + "\"");
  }
  if (a.mesh_forward[1] == a.mesh_up[1]) {
    throw BadInput("--mesh-up: must be at right angles to --mesh-forward, got " + a.mesh_forward + " and " + a.mesh_up);
  }
  j.mesh_axes = {a.mesh_forward, a.mesh_up};
  if (a.mesh) {
    // The mesh is read now, not after the simulation: a missing file is a bad
    // command line (exit 2), one assimp cannot read a run-time failure (exit 1).
    if (const std::string why = io::WhyNotAFile(*a.mesh); !why.empty()) throw BadInput("--mesh: cannot open " + *a.mesh + ": " + why);
    std::ifstream probe(*a.mesh, std::ios::binary);
    if (!probe) throw BadInput("--mesh: cannot open " + *a.mesh + ": " + std::strerror(errno));
    render::MeshData mesh = render::LoadMesh(*a.mesh);
    render::NormalizeMesh(mesh, j.mesh_axes, 1.0, 0.5);  // the run's length and CG come later; this checks the extent
    j.mesh_path = *a.mesh;
  }
  j.encoder_threads = a.threads;
  j.png.zlib_level = a.zlib_level;
  return j;
}

namespace {

// --slurm: scripts for a job array of --shard renders and a final job.
void AddRenderSlurmOptions(CLI::App* c, bool& slurm, SlurmArgs& s) {
  c->add_flag("--slurm", slurm, "write Slurm scripts instead of rendering: a job array over --shard K/N, then one job for "
                                "the stills and videos (OUT/slurm/; docs/rendering.md)");
  AddSlurmOptions(c, s);
}

void CheckRenderSlurmOptions(bool slurm, const SlurmArgs& s, const RenderArgs& a) {
  if (!slurm) {
    if (s.tasks || !s.sbatch_args.empty() || s.submit) throw BadInput("--tasks, --sbatch-arg and --submit go with --slurm");
    return;
  }
  if (a.shard) throw BadInput("--slurm makes its own shards (--tasks N): drop --shard");
  CheckSlurmOptions(s);
}

int Render(const render::RenderJob& job) {
  render::RenderReport rep;
  {
    ProgressBar bar("render", 1.0);
    rep = render::RunRenderJob(job, [&](int done, int total) { bar.Update(total ? double(done) / total : 1.0); });
  }
  std::printf("  render       %d frames in %.1f s (%.1f frames/s): draw %.1f s, readback %.1f s, PNG %.1f s on %d threads\n",
              rep.frames, rep.wall_s, rep.wall_s > 0 ? rep.frames / rep.wall_s : 0.0, rep.draw_s, rep.readback_s,
              rep.encode_s, job.encoder_threads);
  std::printf("               %s via %s; %d sample%s per pixel (--msaa %d)\n", rep.gl_description.c_str(),
              render::ToString(rep.backend), rep.msaa_samples, rep.msaa_samples == 1 ? "" : "s", job.options.msaa_samples);
  if (job.resume) std::printf("  resume       %d frames were there already and readable\n", rep.kept);
  std::printf("  frames       %s/frames/<view>/frame_NNNNNN.png\n", job.out_dir.string().c_str());
  for (const auto& p : rep.stills) std::printf("  still        %s\n", p.string().c_str());
  for (const auto& p : rep.videos) std::printf("  video        %s\n", p.string().c_str());
  return 0;
}

// --at: one still per view and time, at the frame size, named after the time.
int RenderAt(const render::RenderJob& job, const std::string& at) {
  const run::RunData run = run::LoadRunFolder(job.run_dir);
  const std::vector<double> times = TimesInRun("--at", at, run.t_begin_s, run.t_end_s);
  std::vector<render::StillRequest> stills;
  for (render::View v : job.views) {
    for (double t : times) {
      const std::string name = std::string(render::ToString(v)) + "_t" + verify::FormatSnapshotTime(t) + ".png";
      stills.push_back({v, t, job.out_dir / name});
    }
  }
  const render::RenderReport rep = render::RenderStillsAt(job, run, stills);
  std::printf("  render       %d stills in %.2f s\n", rep.frames, rep.wall_s);
  std::printf("               %s via %s; %d sample%s per pixel (--msaa %d)\n", rep.gl_description.c_str(),
              render::ToString(rep.backend), rep.msaa_samples, rep.msaa_samples == 1 ? "" : "s", job.options.msaa_samples);
  for (const auto& p : rep.stills) std::printf("  still        %s\n", p.string().c_str());
  return 0;
}

}  // namespace

Command AddRenderCommand(CLI::App& app) {
  struct Args {
    RenderArgs render;
    std::string target;
    std::optional<std::string> out;
    std::optional<std::string> at;
    bool slurm = false;
    SlurmArgs slurm_args;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("render", "Render a run folder (or a scene, simulated first) into PNG frames, stills "
                                             "and optionally videos");
  c->add_option("TARGET", a->target, "a run folder holding trajectory.csv, or a scene file")->required();
  c->add_option("--out", a->out, "output folder. Default: the run folder (for a scene: out/<scene name>/)");
  AddRenderOptions(c, a->render, true);
  CLI::Option* at = c->add_option("--at", a->at, "stills at these simulated times instead of frames (seconds, "
                                                 "comma-separated): OUT/<view>_t<time>.png at --size, with the frames' overlay");
  AddRenderSlurmOptions(c, a->slurm, a->slurm_args);
  for (const char* other : {"--frames", "--shard", "--resume", "--video", "--no-stills", "--slurm"}) at->excludes(other);
  return {c, [a, c] {
            // Every option is checked before a scene is simulated or a file written.
            render::RenderJob job = MakeJob(a->render);
            CheckRenderSlurmOptions(a->slurm, a->slurm_args, a->render);
            if (a->at) ParseTimes("--at", *a->at);  // the syntax, before anything is simulated
            if (!a->slurm) ProbeBackend(job);  // the batch job's nodes start their own
            fs::path run_dir;
            const int code = ToRunFolder(a->target, a->out, run_dir);
            if (code != 0 && code != kExitStoppedEarly) return code;
            job.run_dir = run_dir;
            job.out_dir = a->out ? fs::path(*a->out) : run_dir;
            if (a->slurm) return Combine(code, RenderOnSlurm(*c, job, a->slurm_args));
            if (a->at) return Combine(code, RenderAt(job, *a->at));
            return Combine(code, Render(job));
          }};
}

Command AddRunCommand(CLI::App& app) {
  struct Args {
    RenderArgs render;
    std::optional<std::string> scene, out;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("run", "The main job: simulate a scene, render both views with videos and stills");
  c->add_option("SCENE", a->scene, "scene file. Default: the built-in paper scenario");
  c->add_option("--out", a->out, "output folder. Default: out/<scene name>/");
  AddRenderOptions(c, a->render, false);
  return {c, [a] {
            a->render.video = !a->render.no_video;
            a->render.video_by_default = true;
            if (a->render.video && render::FfmpegPath().empty()) {
              throw std::runtime_error("run encodes the videos with ffmpeg, which is not on PATH (Debian package: "
                                       "ffmpeg); install it, or give --no-video");
            }
            render::RenderJob job = MakeJob(a->render);
            const figures::FiguresJob fjob = MakeFiguresJob("png,svg", std::nullopt);
            ProbeBackend(job);
            fs::path run_dir;
            const int code = Simulate(a->scene, a->out, &run_dir);
            if (code != 0 && code != kExitStoppedEarly) return code;
            job.run_dir = job.out_dir = run_dir;
            Render(job);
            Figures(fjob, run_dir, run_dir);
            return code;
          }};
}

}  // namespace uavform::app
