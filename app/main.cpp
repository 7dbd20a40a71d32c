// uavform command-line interface. Only wiring: parsing arguments, calling
// sim/ (and render/), printing summaries and mapping errors to exit codes.
//
// Exit codes: 0 success; 1 run-time failure (cannot write output); 2 bad
// input (command line or scene file); 3 the simulation stopped early (a UAV
// left the flight envelope or CVODE failed; its files are still written).

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include "app/progress.hpp"
#include "figures/figures_job.hpp"
#include "render/image_compare.hpp"
#include "render/render_job.hpp"
#include "sim/closed_loop.hpp"
#include "sim/run_output.hpp"
#include "sim/scene_file.hpp"
#include "sim/units.hpp"
#include "uavform_version.hpp"

namespace fs = std::filesystem;
using namespace uavform;

namespace {

constexpr int kExitRunFailure = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitStoppedEarly = 3;

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

Scenario LoadScenario(const std::optional<std::string>& scene) {
  if (!scene) return ParseScene(BuiltinPaperScene(), "paper_hexagon.toml (built-in)");
  return LoadSceneFile(*scene);
}

std::string Vec(const Eigen::Vector3d& v, int precision = 2) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "[%.*f, %.*f, %.*f]", precision, v.x(), precision, v.y(), precision, v.z());
  return buf;
}

void PrintSummary(const Scenario& s, const SimulationResult& r, const fs::path& dir) {
  const auto& id = [&](int u) { return s.uavs[u].id.c_str(); };
  std::printf("uavform %s  scene %s: %zu UAVs, %zu slots, %.0f s\n", kUavformVersion, s.name.c_str(), s.uavs.size(),
              s.slots_m.size(), s.t_end_s);
  std::printf("  assignment   leader %s, cost %.2f m%s\n", id(r.plan.used.leader), r.plan.used.cost_m,
              r.plan.pinned ? " (pinned by the scene)" : "");
  std::printf("  optimum      leader %s, cost %.2f m (%s solver)\n", id(r.plan.optimal.leader), r.plan.optimal.cost_m,
              r.plan.solver.c_str());
  std::printf("  trim         alpha %.3f deg, thrust %.2f N at %.2f m/s (paper's Table 2: 7.681 deg, 240.4 N)\n",
              RadToDeg(r.trim.alpha_rad), r.trim.thrust_N, r.trim.V_mps);
  std::printf("  w(0)         %s m^2\n", Vec(r.w0_m2).c_str());
  if (r.t_converged_s) {
    std::printf("  converged    max w <= %g m^2 at t = %.2f s\n", s.converged_w_m2, *r.t_converged_s);
  } else {
    std::printf("  converged    never (max w stayed above %g m^2)\n", s.converged_w_m2);
  }
  if (!r.w_m2.empty()) std::printf("  w(%.0f s)     %s m^2\n", r.t_s.back(), Vec(r.w_m2.back(), 4).c_str());
  std::printf("  separation   min %.2f m at t = %.2f s\n", r.min_separation_m, r.min_separation_t_s);
  std::printf("  Algorithm 1  %d calls, %.1f iterations mean, %d max, %d unconverged\n", r.sng_calls,
              r.pi_iterations_mean, r.pi_iterations_max, r.pi_unconverged_calls);
  std::printf("  inputs       clipped in %.1f %% of UAV control samples\n", 100.0 * r.input_saturation_fraction);
  std::printf("  status       %s at t = %.2f s; wall %.3f s (%.0fx real time)\n", ToString(r.status), r.t_stop_s,
              r.wall_time_s, r.wall_time_s > 0 ? r.t_stop_s / r.wall_time_s : 0.0);
  if (!r.status_message.empty()) std::printf("               %s\n", r.status_message.c_str());
  std::printf("  output       %s/{trajectory.csv, w.csv, summary.json}\n", dir.string().c_str());
}

// Simulates and writes the run folder; returns the exit code. dir_out
// receives the folder written.
int Simulate(const std::optional<std::string>& scene, const std::optional<std::string>& out, fs::path* dir_out = nullptr) {
  const Scenario s = LoadScenario(scene);  // throws SceneError before anything is written
  const fs::path dir = out ? fs::path(*out) : fs::path("out") / s.name;
  if (dir_out) *dir_out = dir;
  SimulationResult r;
  {
    app::ProgressBar bar("simulate " + s.name, s.t_end_s);
    r = RunClosedLoop(s, [&](double t) { bar.Update(t); });
  }
  WriteRunOutputs(dir, s, r);
  PrintSummary(s, r, dir);
  if (r.status != RunStatus::kCompleted) {
    std::fprintf(stderr, "uavform: simulation stopped early: %s\n", r.status_message.c_str());
    return kExitStoppedEarly;
  }
  return 0;
}

struct RenderArgs {
  std::string view = "both";
  std::string size = "1280x720";
  double fps = 30;
  std::optional<std::string> frames, shard;
  bool video = false;
  std::string backend = "osmesa";
  std::optional<std::string> mesh;
  std::string mesh_forward = "+x", mesh_up = "+z";
  std::string camera = "auto";
  int msaa = 4;
  double trail_s = 0;
  std::string background = "#ffffff";
  double mesh_scale = 0, stretch = 0;
  bool no_stills = false;
  int threads = 2;
  int zlib_level = 1;
};

void AddRenderOptions(CLI::App* c, RenderArgs& a, bool full) {
  c->add_option("--view", a.view, "inertial, relative or both")->check(CLI::IsMember({"inertial", "relative", "both"}))->capture_default_str();
  c->add_option("--size", a.size, "frame size WxH in pixels (stills are 1.5x)")->capture_default_str();
  c->add_option("--fps", a.fps, "frames per simulated second")->check(CLI::Range(0.1, 240.0))->capture_default_str();
  if (full) {
    c->add_option("--frames", a.frames, "render frames A:B only (half-open, 0-based; either end may be empty)");
    c->add_option("--shard", a.shard, "render every N-th frame starting at K (K/N), for splitting a render across jobs");
  }
  c->add_flag("--video", a.video, "also encode OUT/<view>.mp4 (H.264, ffmpeg)");
  c->add_option("--backend", a.backend, "OpenGL backend: osmesa (default) or egl")->check(CLI::IsMember({"osmesa", "egl"}))->capture_default_str();
  c->add_option("--mesh", a.mesh, "aircraft mesh, any format assimp reads (default: assets/cessna172_0p35.glb)");
  c->add_option("--mesh-forward", a.mesh_forward, "the mesh file's nose axis: +x -x +y -y +z -z")->capture_default_str();
  c->add_option("--mesh-up", a.mesh_up, "the mesh file's up axis")->capture_default_str();
  c->add_option("--camera", a.camera, "auto, chase, top or side")->check(CLI::IsMember({"auto", "chase", "top", "side"}))->capture_default_str();
  c->add_option("--msaa", a.msaa, "multisample count (clamped to GL_MAX_SAMPLES, 4 on llvmpipe)")->check(CLI::Range(1, 16))->capture_default_str();
  c->add_option("--trail", a.trail_s, "trail length in seconds; 0 = the whole flight so far")->check(CLI::NonNegativeNumber)->capture_default_str();
  c->add_option("--background", a.background, "background colour #rrggbb")->capture_default_str();
  c->add_option("--mesh-scale", a.mesh_scale, "aircraft visibility scale; 0 = automatic (shown on the image)")->check(CLI::NonNegativeNumber)->capture_default_str();
  c->add_option("--stretch", a.stretch, "inertial view y/z stretch; 0 = automatic, 1 = true aspect")->check(CLI::NonNegativeNumber)->capture_default_str();
  c->add_flag("--no-stills", a.no_stills, "skip the final stills");
  c->add_option("--threads", a.threads, "PNG encoder threads")->check(CLI::Range(1, 64))->capture_default_str();
  c->add_option("--png-level", a.zlib_level, "zlib level of frames, 0-9")->check(CLI::Range(0, 9))->capture_default_str();
}

std::pair<int, int> ParsePair(const std::string& s, char sep, const char* what) {
  const size_t p = s.find(sep);
  if (p == std::string::npos) throw BadInput(std::string(what) + ": expected two numbers separated by '" + sep + "', got \"" + s + "\"");
  try {
    const std::string a = s.substr(0, p), b = s.substr(p + 1);
    return {a.empty() ? -1 : std::stoi(a), b.empty() ? -1 : std::stoi(b)};
  } catch (const std::exception&) {
    throw BadInput(std::string(what) + ": expected integers, got \"" + s + "\"");
  }
}

// Checks the render options and turns them into a job; the caller sets the
// run and output folders once the run exists.
render::RenderJob MakeJob(const RenderArgs& a) {
  render::RenderJob j;
  if (a.view == "inertial") j.views = {render::View::kInertial};
  if (a.view == "relative") j.views = {render::View::kRelative};
  const auto [w, h] = ParsePair(a.size, 'x', "--size");
  if (w < 16 || h < 16 || w > 8192 || h > 8192) throw BadInput("--size: width and height must be in 16..8192");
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
    const auto [f0, f1] = ParsePair(*a.frames, ':', "--frames");
    if (f0 >= 0) j.first_frame = f0;
    if (f1 >= 0) j.end_frame = f1;
  }
  if (a.shard) {
    const auto [k, n] = ParsePair(*a.shard, '/', "--shard");
    if (n < 1 || k < 0 || k >= n) throw BadInput("--shard K/N: need 0 <= K < N");
    j.shard_index = k;
    j.shard_count = n;
  }
  j.video = a.video;
  j.stills = !a.no_stills;
  j.backend = render::ParseBackend(a.backend);
  if (a.mesh) j.mesh_path = *a.mesh;
  j.mesh_axes = {a.mesh_forward, a.mesh_up};
  j.encoder_threads = a.threads;
  j.png.zlib_level = a.zlib_level;
  return j;
}

int Render(const render::RenderJob& job) {
  render::RenderReport rep;
  {
    app::ProgressBar bar("render", 1.0);
    rep = render::RunRenderJob(job, [&](int done, int total) { bar.Update(total ? double(done) / total : 1.0); });
  }
  std::printf("  render       %d frames in %.1f s (%.1f frames/s): draw %.1f s, readback %.1f s, PNG %.1f s on %d threads\n",
              rep.frames, rep.wall_s, rep.wall_s > 0 ? rep.frames / rep.wall_s : 0.0, rep.draw_s, rep.readback_s,
              rep.encode_s, job.encoder_threads);
  std::printf("               %s via %s\n", rep.gl_description.c_str(), render::ToString(job.backend));
  std::printf("  frames       %s/frames/<view>/frame_NNNNNN.png\n", job.out_dir.string().c_str());
  for (const auto& p : rep.stills) std::printf("  still        %s\n", p.string().c_str());
  for (const auto& p : rep.videos) std::printf("  video        %s\n", p.string().c_str());
  return 0;
}

bool IsRunFolder(const std::string& p) {
  std::error_code ec;
  return fs::is_directory(p, ec) && fs::exists(fs::path(p) / "trajectory.csv", ec);
}

// Checks the options of `figures` (before anything is simulated or written).
figures::FiguresJob MakeFiguresJob(const std::string& formats, const std::optional<std::string>& compare) {
  figures::FiguresJob job;
  job.formats.clear();
  std::stringstream ss(formats);
  std::string f;
  while (std::getline(ss, f, ',')) {
    try {
      job.formats.push_back(figures::ParseFormat(f));
    } catch (const std::invalid_argument& e) {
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

// A run folder as given, or a scene simulated into one; returns Simulate's
// exit code (0 for a folder).
int ToRunFolder(const std::string& target, const std::optional<std::string>& out, fs::path& run_dir) {
  if (IsRunFolder(target)) {
    run_dir = target;
    return 0;
  }
  if (fs::is_directory(target)) throw BadInput(target + " is a folder without trajectory.csv");
  return Simulate(target, out, &run_dir);
}

int Compare(const std::string& a, const std::string& b, const render::CompareTolerance& tol, const std::optional<std::string>& diff) {
  // An image that cannot be read is bad input (exit 2), not a difference (exit 1).
  auto read = [](const std::string& path) {
    try {
      return render::ReadPng(path);
    } catch (const std::exception& e) {
      throw BadInput(e.what());
    }
  };
  const render::RgbImage ia = read(a), ib = read(b);
  const render::CompareResult r = render::CompareImages(ia, ib, tol);
  std::printf("%s\n", r.Describe().c_str());
  if (diff && r.same_size) render::WritePng(*diff, render::DiffImage(ia, ib, tol));
  return r.match ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"uavform: leader-follower formation reconfiguration of fixed-wing UAVs under the multiplayer "
               "Stackelberg-Nash game of Zhu & Wu (Drones 2025, 9(6), 439), simulated with SUNDIALS CVODE."};
  app.set_version_flag("--version", std::string("uavform ") + kUavformVersion);
  app.require_subcommand(1);

  std::optional<std::string> scene, out;
  CLI::App* sim = app.add_subcommand("simulate", "Run the closed loop on a scene and write trajectory.csv, w.csv and "
                                                 "summary.json");
  sim->add_option("SCENE", scene, "Scene file (TOML). Default: the built-in paper scenario (scenes/paper_hexagon.toml)");
  sim->add_option("--out", out, "Output folder. Default: out/<scene name>/");

  RenderArgs rargs;
  std::string target;
  std::optional<std::string> rout;
  CLI::App* ren = app.add_subcommand("render", "Render a run folder (or a scene, simulated first) into PNG frames, stills "
                                               "and optionally videos");
  ren->add_option("TARGET", target, "a run folder holding trajectory.csv, or a scene file")->required();
  ren->add_option("--out", rout, "output folder. Default: the run folder (for a scene: out/<scene name>/)");
  AddRenderOptions(ren, rargs, true);

  std::optional<std::string> run_scene, run_out;
  RenderArgs run_args;
  run_args.video = true;
  CLI::App* run = app.add_subcommand("run", "The main job: simulate a scene, render both views with videos and stills");
  run->add_option("SCENE", run_scene, "scene file. Default: the built-in paper scenario");
  run->add_option("--out", run_out, "output folder. Default: out/<scene name>/");
  AddRenderOptions(run, run_args, false);

  std::string fig_target, fig_formats = "png,svg";
  std::optional<std::string> fig_out, fig_compare;
  CLI::App* fig = app.add_subcommand("figures", "Plot the paper's figures (3, 6-11) and more for a run, and write "
                                                "report.md and report.html");
  fig->add_option("TARGET", fig_target, "a run folder, or a scene file (simulated first)")->required();
  fig->add_option("--format", fig_formats, "comma-separated: png, svg, pdf")->capture_default_str();
  fig->add_option("--out", fig_out, "output folder. Default: the run folder");
  fig->add_option("--compare", fig_compare, "a second run folder to overlay (dashed); writes *_compare figures and compare.md/.html instead of the report");

  std::string cmp_a, cmp_b;
  std::optional<std::string> cmp_diff;
  render::CompareTolerance tol;
  CLI::App* cmp = app.add_subcommand("compare", "Compare two PNGs with a tolerance; exit 0 if they match, 1 if not, 2 if one cannot be read");
  cmp->add_option("A", cmp_a, "first image")->required();
  cmp->add_option("B", cmp_b, "second image")->required();
  cmp->add_option("--tolerance", tol.channel_tolerance, "per-channel difference a pixel may have and still pass")->capture_default_str();
  cmp->add_option("--min-pass", tol.min_pass_fraction, "fraction of pixels that must pass")->capture_default_str();
  cmp->add_option("--max-mean", tol.max_mean_abs_diff, "largest mean absolute channel difference")->capture_default_str();
  cmp->add_option("--diff", cmp_diff, "write an amplified difference image here");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }

  try {
    if (*sim) return Simulate(scene, out);
    // Every option is checked before a scene is simulated or a file written.
    if (*ren) {
      render::RenderJob job = MakeJob(rargs);
      fs::path run_dir;
      if (const int code = ToRunFolder(target, rout, run_dir); code != 0 && code != kExitStoppedEarly) return code;
      job.run_dir = run_dir;
      job.out_dir = rout ? fs::path(*rout) : run_dir;
      return Render(job);
    }
    if (*run) {
      render::RenderJob job = MakeJob(run_args);
      const figures::FiguresJob fjob = MakeFiguresJob("png,svg", std::nullopt);
      fs::path run_dir;
      const int code = Simulate(run_scene, run_out, &run_dir);
      if (code != 0 && code != kExitStoppedEarly) return code;
      job.run_dir = job.out_dir = run_dir;
      Render(job);
      Figures(fjob, run_dir, run_dir);
      return code;
    }
    if (*cmp) return Compare(cmp_a, cmp_b, tol, cmp_diff);
    if (*fig) {
      const figures::FiguresJob fjob = MakeFiguresJob(fig_formats, fig_compare);
      fs::path run_dir;
      if (const int code = ToRunFolder(fig_target, fig_out, run_dir); code != 0 && code != kExitStoppedEarly) return code;
      return Figures(fjob, run_dir, fig_out ? fs::path(*fig_out) : run_dir);
    }
  } catch (const SceneError& e) {
    std::fprintf(stderr, "uavform: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const BadInput& e) {
    std::fprintf(stderr, "uavform: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "uavform: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uavform: error: %s\n", e.what());
    return kExitRunFailure;
  }
  return 0;
}
