// `uavform simulate`: the closed loop on a scene, written as a run folder.

#include <cstdio>

#include "app/cli.hpp"
#include "sim/builtin_scenes.hpp"
#include "app/progress.hpp"
#include "io/interrupt.hpp"
#include "sim/closed_loop.hpp"
#include "sim/run_output.hpp"
#include "sim/scene_file.hpp"
#include "sim/units.hpp"
#include "uavform_version.hpp"

namespace fs = std::filesystem;

namespace uavform::app {
namespace {

std::string Vec(const Eigen::Vector3d& v, int precision = 2) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "[%.*f, %.*f, %.*f]", precision, v.x(), precision, v.y(), precision, v.z());
  return buf;
}

// The air and the safety filter, when the scene has them.
void PrintAirAndSafety(const Scenario& s, const SimulationResult& r) {
  const AtmosphereSpec& a = s.atmosphere;
  if (!a.calm()) {
    std::string air;
    if (!a.wind.steady_mps.isZero(0.0)) {
      air = "wind " + Vec(a.wind.steady_mps, 1) + " m/s" + (a.wind.shear == ShearModel::kLog ? " at 20 ft, log shear" : "");
    }
    if (a.turbulence.model == TurbulenceModel::kDryden) {
      char b[96];
      std::snprintf(b, sizeof b, "Dryden W20 %.2f m/s (%s, seed %llu)", a.turbulence.w20_mps, ToString(a.turbulence.field),
                    static_cast<unsigned long long>(a.turbulence.seed));
      air += (air.empty() ? "" : "; ") + std::string(b);
    }
    if (!a.gusts.empty()) air += (air.empty() ? "" : "; ") + std::to_string(a.gusts.size()) + " gust(s)";
    std::printf("  air          %s; cruise airspeed %.2f m/s\n", air.c_str(), r.trim.V_mps);
  }
  if (s.safety.enabled) {
    std::printf("  safety       D = %g m: changed %.1f %% of UAV control samples, %ld infeasible\n", s.safety.min_distance_m,
                100.0 * r.safety_active_fraction, r.safety_infeasible_samples);
  }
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
  if (r.w_final_m2) {
    char label[32];
    std::snprintf(label, sizeof label, "w(%g s)", r.t_stop_s);
    std::printf("  %-12s %s m^2\n", label, Vec(*r.w_final_m2, 4).c_str());
  }
  std::printf("  separation   min %.2f m at t = %.2f s (%s and %s)\n", r.min_separation_m, r.min_separation_t_s,
              id(r.min_separation_pair[0]), id(r.min_separation_pair[1]));
  if (s.controller.kind == ControllerKind::kSng) {
    std::printf("  Algorithm 1  %d calls, %.1f iterations mean, %d max, %d unconverged\n", r.sng_calls,
                r.pi_iterations_mean, r.pi_iterations_max, r.pi_unconverged_calls);
  } else {
    std::printf("  controller   %s, k = %g /s (Algorithm 1 not used)\n", ToString(s.controller.kind), s.controller.gain_per_s);
  }
  PrintAirAndSafety(s, r);
  std::printf("  inputs       clipped in %.1f %% of UAV control samples\n", 100.0 * r.input_saturation_fraction);
  std::printf("  status       %s at t = %.2f s; wall %.3f s (%.0fx real time)\n", ToString(r.status), r.t_stop_s,
              r.wall_time_s, r.wall_time_s > 0 ? r.t_stop_s / r.wall_time_s : 0.0);
  if (!r.status_message.empty()) std::printf("               %s\n", r.status_message.c_str());
  std::printf("  output       %s/{trajectory.csv, w.csv, summary.json}\n", dir.string().c_str());
}

}  // namespace

namespace {
std::vector<std::string>& CommandLineStore() {
  static std::vector<std::string> args;
  return args;
}
}  // namespace

void SetCommandLine(int argc, char** argv) { CommandLineStore().assign(argv, argv + argc); }
const std::vector<std::string>& CommandLine() { return CommandLineStore(); }

Scenario LoadScenario(const std::optional<std::string>& scene) {
  if (!scene) return ParseScene(BuiltinPaperScene(), "paper_hexagon.toml (built-in)");
  // A shipped scene by name (`uavform run vee_nine`), unless a file has that name.
  std::error_code ec;
  if (!fs::is_regular_file(*scene, ec) && scene->find('/') == std::string::npos && !fs::path(*scene).has_extension()) {
    if (const auto text = BuiltinScene(*scene)) return ParseScene(*text, *scene + ".toml (built-in)");
  }
  return LoadSceneFile(*scene);
}

int Simulate(const std::optional<std::string>& scene, const std::optional<std::string>& out, fs::path* dir_out) {
  if (out && out->empty()) throw BadInput("--out: the output folder must not be empty");
  const Scenario s = LoadScenario(scene);  // throws SceneError before anything is written
  const fs::path dir = out ? fs::path(*out) : fs::path("out") / s.name;
  if (dir_out) *dir_out = dir;
  SimulationResult r;
  {
    ProgressBar bar("simulate " + s.name, s.t_end_s);
    // An interruption unwinds out of the closed loop; the run folder writer
    // then removes its temporary files and leaves the folder as it was.
    r = SimulateToFolder(
        dir, s,
        [&](double t) {
          bar.Update(t);
          io::ThrowIfInterrupted();
        },
        CommandLine());
  }
  PrintSummary(s, r, dir);
  if (r.status != RunStatus::kCompleted) {
    std::fprintf(stderr, "uavform: simulation stopped early: %s\n", r.status_message.c_str());
    return kExitStoppedEarly;
  }
  return 0;
}

bool IsRunFolder(const std::string& p) {
  std::error_code ec;
  return fs::is_directory(p, ec) && fs::exists(fs::path(p) / "trajectory.csv", ec);
}

int ToRunFolder(const std::string& target, const std::optional<std::string>& out, fs::path& run_dir) {
  if (out && out->empty()) throw BadInput("--out: the output folder must not be empty");
  if (IsRunFolder(target)) {
    run_dir = target;
    return 0;
  }
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw BadInput(target + " is a folder without trajectory.csv");
  return Simulate(target, out, &run_dir);
}

Command AddSimulateCommand(CLI::App& app) {
  struct Args {
    std::optional<std::string> scene, out;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("simulate", "Run the closed loop on a scene and write trajectory.csv, w.csv and "
                                               "summary.json");
  c->add_option("SCENE", a->scene, "Scene file (TOML). Default: the built-in paper scenario (scenes/paper_hexagon.toml)");
  c->add_option("--out", a->out, "Output folder. Default: out/<scene name>/");
  return {c, [a] { return Simulate(a->scene, a->out); }};
}

}  // namespace uavform::app
