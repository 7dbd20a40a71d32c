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
#include <string>

#include "app/progress.hpp"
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

// Simulates and writes the run folder; returns the exit code.
int Simulate(const std::optional<std::string>& scene, const std::optional<std::string>& out) {
  const Scenario s = LoadScenario(scene);  // throws SceneError before anything is written
  const fs::path dir = out ? fs::path(*out) : fs::path("out") / s.name;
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

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }

  try {
    if (*sim) return Simulate(scene, out);
  } catch (const SceneError& e) {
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
