// Simulator benchmarks: the paper scenario (default, ARKODE, chi0 =
// "previous", both), Algorithm 1 per call, assignment
// at 10/50/200 UAVs, and a 50-UAV closed loop. Run:
//   build/bench/uavform_sim_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <random>

#include "sim/assignment.hpp"
#include "sim/closed_loop.hpp"
#include "sim/safety_filter.hpp"
#include "sim/scene_file.hpp"

namespace uavform {
namespace {

Scenario Scene(const char* name) {
  return LoadSceneFile(std::string(UAVFORM_SOURCE_DIR) + "/scenes/" + name + ".toml");
}

// The paper scenario's first 40 s with the given integrator and start of
// Algorithm 1 (the scene's own: CVODE, chi0 = (1, 1, 1)).
void PaperScenario40s(benchmark::State& state, IntegratorKind integrator, Chi0Start chi0) {
  Scenario s = Scene("paper_hexagon");
  s.t_end_s = 40.0;
  s.integrator = integrator;
  s.chi0_start = chi0;
  long steps = 0, rhs = 0;
  double iterations = 0;
  for (auto _ : state) {
    SimulationResult r = RunClosedLoop(s);
    benchmark::DoNotOptimize(r.w_final_m2);
    steps = r.integrator_steps;
    rhs = r.rhs_evals;
    iterations = r.pi_iterations_mean;
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(40.0 * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["rhs_evals"] = static_cast<double>(rhs);
  state.counters["pi_iterations"] = iterations;
}

void BM_PaperScenario40s(benchmark::State& state) {
  PaperScenario40s(state, IntegratorKind::kCvode, Chi0Start::kFixed);
}
BENCHMARK(BM_PaperScenario40s)->Unit(benchmark::kMillisecond);

void BM_PaperScenario40sArkode(benchmark::State& state) {
  PaperScenario40s(state, IntegratorKind::kArkode, Chi0Start::kFixed);
}
BENCHMARK(BM_PaperScenario40sArkode)->Unit(benchmark::kMillisecond);

void BM_PaperScenario40sChi0Previous(benchmark::State& state) {
  PaperScenario40s(state, IntegratorKind::kCvode, Chi0Start::kPrevious);
}
BENCHMARK(BM_PaperScenario40sChi0Previous)->Unit(benchmark::kMillisecond);

void BM_PaperScenario40sArkodeChi0Previous(benchmark::State& state) {
  PaperScenario40s(state, IntegratorKind::kArkode, Chi0Start::kPrevious);
}
BENCHMARK(BM_PaperScenario40sArkodeChi0Previous)->Unit(benchmark::kMillisecond);

// The paper scene in moderate Dryden turbulence (frozen field) with the
// safety filter on, beside BM_PaperScenario40s: the cost of the air and the
// filter (target: at most 1.3 times the calm, unfiltered run).
void BM_PaperScenario40sTurbulenceAndSafety(benchmark::State& state) {
  Scenario s = Scene("paper_hexagon");
  s.t_end_s = 40.0;
  s.atmosphere.turbulence.model = TurbulenceModel::kDryden;
  s.safety.enabled = true;
  long steps = 0, rhs = 0, active = 0;
  for (auto _ : state) {
    SimulationResult r = RunClosedLoop(s);
    benchmark::DoNotOptimize(r.w_final_m2);
    steps = r.integrator_steps;
    rhs = r.rhs_evals;
    active = static_cast<long>(1000 * r.safety_active_fraction);
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(40.0 * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["rhs_evals"] = static_cast<double>(rhs);
  state.counters["filter_active_permille"] = static_cast<double>(active);
}
BENCHMARK(BM_PaperScenario40sTurbulenceAndSafety)->Unit(benchmark::kMillisecond);

// The safety filter alone, on the paper's start with every command pointing
// one UAV at its neighbour (the filter must act for each).
void BM_SafetyFilterPaperStart(benchmark::State& state) {
  const Scenario s = Scene("paper_hexagon");
  std::vector<Eigen::Vector3d> p, v, w, dv;
  for (const auto& u : s.uavs) {
    p.push_back(u.position_m);
    v.push_back(s.cruise_velocity_mps);
    w.push_back(Eigen::Vector3d::Zero());
  }
  for (size_t i = 0; i < p.size(); ++i) dv.push_back(2.9 * (p[(i + 1) % p.size()] - p[i]).normalized());
  SafetyInput in{p, v, w, dv, 3, s.cruise_velocity_mps, 3.0, s.v_min_mps};
  SafetySpec spec;
  spec.enabled = true;
  spec.min_distance_m = 12.0;
  for (auto _ : state) benchmark::DoNotOptimize(FilterCommands(spec, in));
}
BENCHMARK(BM_SafetyFilterPaperStart)->Unit(benchmark::kMicrosecond);

void BM_Algorithm1PaperInitialState(benchmark::State& state) {
  const Scenario s = Scene("paper_hexagon");
  // The paper's t = 0 state with its pinned assignment.
  const TaskPlan plan = PlanTasks(s);
  std::vector<Eigen::Vector3d> followers, offsets;
  for (size_t u = 0; u < s.uavs.size(); ++u) {
    if (static_cast<int>(u) == plan.used.leader) continue;
    followers.push_back(s.uavs[u].position_m);
    offsets.push_back(s.slots_m[plan.used.slot_of_uav[u]]);
  }
  const FormationDeviation f = ComputeFormationDeviation(s.uavs[plan.used.leader].position_m, followers, offsets);
  int iterations = 0;
  for (auto _ : state) {
    SngResult r = SolveSng(f, s.scaled_weights(), s.sng);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.policy.dv_leader_mps);
  }
  state.counters["pi_iterations"] = iterations;
}
BENCHMARK(BM_Algorithm1PaperInitialState)->Unit(benchmark::kMicrosecond);

void BM_AssignmentPolynomial(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937 rng(n);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double spread = 20.0 * std::sqrt(n);
  std::vector<Eigen::Vector3d> pos(n), slots(n - 1);
  for (auto& p : pos) p = {spread * u(rng), spread * u(rng), 500 + 10 * u(rng)};
  for (auto& d : slots) d = {0.7 * spread * u(rng), 0.7 * spread * u(rng), 0.0};
  for (auto _ : state) {
    Assignment a = SolveAssignmentPolynomial(pos, slots);
    benchmark::DoNotOptimize(a.cost_m);
  }
}
BENCHMARK(BM_AssignmentPolynomial)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMillisecond);

void BM_AssignmentExhaustivePaper(benchmark::State& state) {
  const Scenario s = Scene("paper_hexagon");
  std::vector<Eigen::Vector3d> pos;
  for (const auto& u : s.uavs) pos.push_back(u.position_m);
  for (auto _ : state) {
    Assignment a = SolveAssignmentExhaustive(pos, s.slots_m);
    benchmark::DoNotOptimize(a.cost_m);
  }
}
BENCHMARK(BM_AssignmentExhaustivePaper)->Unit(benchmark::kMillisecond);

void BM_Swarm50ClosedLoop60s(benchmark::State& state) {
  Scenario s = Scene("swarm_64");
  s.uavs.resize(50);  // 49 followers over the 63 grid slots
  s.t_end_s = 60.0;
  for (auto _ : state) {
    SimulationResult r = RunClosedLoop(s);
    benchmark::DoNotOptimize(r.w_final_m2);
  }
}
BENCHMARK(BM_Swarm50ClosedLoop60s)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace uavform

BENCHMARK_MAIN();
