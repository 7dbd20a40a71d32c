#include "sim/run_output.hpp"

#include <memory>

#include "run/run_summary.hpp"
#include "run/run_writer.hpp"
#include "sim/units.hpp"

namespace uavform {
namespace {

run::SlotMap MappingOf(const Scenario& s, const Assignment& a) {
  run::SlotMap m;
  for (size_t u = 0; u < s.uavs.size(); ++u) m[s.uavs[u].id] = static_cast<int>(u) == a.leader ? 0 : a.slot_of_uav[u] + 1;
  return m;
}

run::TrackSample ToTrackSample(double t_s, const UavSample& x) {
  run::TrackSample s;
  s.t_s = t_s;
  s.position_m = {x.state.x_m, x.state.y_m, x.state.z_m};
  s.V_mps = x.state.V_mps;
  s.gamma_rad = x.state.gamma_rad;
  s.psi_rad = x.state.psi_rad;
  s.thrust_N = x.input.thrust_N;
  s.alpha_rad = x.input.alpha_rad;
  s.sigma_rad = x.input.sigma_rad;
  s.dv_raw_mps = x.dv_raw_mps;
  s.dv_cmd_mps = x.dv_cmd_mps;
  s.wind_mps = x.wind_mps;
  s.safety_change_mps = x.safety_change_mps;
  return s;
}

run::WSample ToWSample(const FormationSample& f) {
  run::WSample w;
  w.t_s = f.t_s;
  w.w_m2 = f.w_m2;
  w.pi_iterations = f.pi_iterations;
  w.pi_converged = f.pi_converged;
  w.pi_delta_chi = f.pi_delta_chi;
  w.pi_hjb_residual = f.pi_hjb_residual;
  return w;
}

// Streams each sample into a run folder as the run produces it.
class RunFolderSink final : public SampleSink {
 public:
  RunFolderSink(std::filesystem::path dir, const Scenario& s) : dir_(std::move(dir)), s_(s) {}
  void Begin(const SimulationResult& header) override {
    std::vector<run::UavRole> roles;
    for (int u = 0; u < header.n_uav(); ++u) {
      roles.push_back({s_.uavs[u].id, header.slot_number[u] == 0, header.slot_number[u]});
    }
    row_.resize(roles.size());
    writer_ = std::make_unique<run::RunFolderWriter>(dir_, std::move(roles), "WriteRunOutputs()");
  }
  void Record(const FormationSample& f) override {
    for (size_t u = 0; u < f.uavs.size(); ++u) row_[u] = ToTrackSample(f.t_s, f.uavs[u]);
    writer_->Append(f.t_s, row_, ToWSample(f));
  }
  run::RunFolderWriter* writer() { return writer_.get(); }

 private:
  std::filesystem::path dir_;
  const Scenario& s_;
  std::unique_ptr<run::RunFolderWriter> writer_;
  std::vector<run::TrackSample> row_;
};

}  // namespace

// What the scene set of the air, the safety filter and the controller, and
// what the filter did.
void AddAirSafetyAndController(const Scenario& s, const SimulationResult& r, run::RunSummary& j) {
  const AtmosphereSpec& a = s.atmosphere;
  run::AtmosphereSummary& air = j.atmosphere;
  air.wind_steady_mps = a.wind.steady_mps;
  air.wind_shear = ToString(a.wind.shear);
  air.wind_z0_m = a.wind.z0_m;
  air.ground_altitude_m = a.wind.ground_altitude_m;
  air.turbulence_model = ToString(a.turbulence.model);
  air.turbulence_w20_mps = a.turbulence.w20_mps;
  air.turbulence_field = ToString(a.turbulence.field);
  air.turbulence_seed = static_cast<long long>(a.turbulence.seed);
  air.gust_start_s.emplace();
  air.gust_length_m.emplace();
  air.gust_amplitude_mps.emplace();
  for (const GustSpec& g : a.gusts) {
    air.gust_start_s->push_back(g.start_s);
    air.gust_length_m->push_back(g.length_m);
    air.gust_amplitude_mps->push_back(g.amplitude_mps);
  }
  const SafetySpec& f = s.safety;
  j.safety = {f.enabled, f.min_distance_m, f.sensing_radius_m, f.alpha1_per_s, f.alpha2_per_s, f.tau_v_s, f.leader_share,
              f.stall_margin_mps};
  j.controller_kind = ToString(s.controller.kind);
  j.controller_gain_per_s = s.controller.gain_per_s;
  j.safety_active_fraction = r.safety_active_fraction;
  j.safety_infeasible_samples = r.safety_infeasible_samples;
}

run::RunSummary MakeRunSummary(const Scenario& s, const SimulationResult& r, const std::vector<std::string>& command_line) {
  auto id = [&](int u) { return s.uavs[u].id; };
  run::RunSummary j;
  j.scene = s.name;
  j.description = s.description;
  j.status = ToString(r.status);
  j.status_message = r.status_message;
  j.t_stop_s = r.t_stop_s;
  j.leader = id(r.plan.used.leader);
  j.assignment = MappingOf(s, r.plan.used);
  j.assignment_cost_m = r.plan.used.cost_m;
  j.assignment_pinned = r.plan.pinned;
  j.assignment_solver = r.plan.solver;
  j.optimal_leader = id(r.plan.optimal.leader);
  j.optimal_assignment = MappingOf(s, r.plan.optimal);
  j.optimal_assignment_cost_m = r.plan.optimal.cost_m;
  j.slots_m = s.slots_m;
  j.w0_m2 = r.w0_m2;
  j.converged_w_m2 = s.converged_w_m2;
  j.t_converged_s = r.t_converged_s;
  j.t_converged_1m2_s = r.t_converged_1m2_s;
  j.w_final_m2 = r.w_final_m2;
  j.min_separation_m = r.min_separation_m;
  j.min_separation_t_s = r.min_separation_t_s;
  j.trim = {RadToDeg(r.trim.alpha_rad), r.trim.thrust_N, r.trim.V_mps, r.trim.residual};
  j.pi_iterations_mean = r.pi_iterations_mean;
  j.pi_iterations_max = r.pi_iterations_max;
  j.pi_unconverged_calls = r.pi_unconverged_calls;
  j.sng_calls = r.sng_calls;
  j.input_saturation_fraction = r.input_saturation_fraction;
  j.input_limits = {s.limits.thrust_min_N, s.limits.thrust_max_N, RadToDeg(s.limits.alpha_min_rad),
                    RadToDeg(s.limits.alpha_max_rad), RadToDeg(s.limits.sigma_max_rad)};
  j.relative_origin_m = s.relative_origin_m;
  j.relative_velocity_mps = s.cruise_velocity_mps;
  j.length_m = s.airframe.length_m;
  j.semi_span_m = s.airframe.semi_span_m;
  j.cg_fraction = s.airframe.cg_fraction;
  j.scene_source = s.source;
  run::SettingsSummary& g = j.settings;
  g.q_leader = s.weights.q_leader;
  g.r_leader = s.weights.r_leader;
  g.q_follower = s.weights.q_follower;
  g.r_follower = s.weights.r_follower;
  g.c = s.weights.c;
  g.d = s.weights.d;
  g.weight_scale = s.weight_scale;
  g.chi0 = s.sng.chi0;
  g.chi0_start = ToString(s.chi0_start);
  g.tolerance = s.sng.tolerance;
  g.max_iterations = s.sng.max_iterations;
  g.limiter = ToString(s.limiter.kind);
  g.dv_max_mps = s.limiter.dv_max_mps;
  g.kp = s.gains.kp;
  g.kd = s.gains.kd;
  g.actuator_tau_s = Eigen::Vector3d(s.lag.thrust_s, s.lag.alpha_s, s.lag.sigma_s);
  g.altitude_m = s.altitude_m;
  g.cruise_velocity_mps = s.cruise_velocity_mps;
  g.integrator = ToString(s.integrator);
  g.rtol = s.rtol;
  j.t_end_s = s.t_end_s;
  j.control_rate_hz = s.control_rate_hz;
  j.output_rate_hz = s.output_rate_hz;
  j.wall_time_s = r.wall_time_s;
  j.integrator_method = ToString(s.integrator);
  j.integrator_steps = r.integrator_steps;
  j.integrator_rhs_evals = r.rhs_evals;
  if (!command_line.empty()) j.command = command_line;
  j.min_separation_pair = std::vector<std::string>{id(r.min_separation_pair[0]), id(r.min_separation_pair[1])};
  AddAirSafetyAndController(s, r, j);
  return j;
}

std::string SummaryJson(const Scenario& s, const SimulationResult& r, const std::vector<std::string>& command_line) {
  return run::SummaryJson(MakeRunSummary(s, r, command_line));
}

SimulationResult SimulateToFolder(const std::filesystem::path& dir, const Scenario& s, const ProgressFn& progress,
                                  const std::vector<std::string>& command_line) {
  RunFolderSink sink(dir, s);
  const SimulationResult r = RunClosedLoop(s, &sink, progress);
  // Build the summary before anything under a final name changes.
  const std::string summary = SummaryJson(s, r, command_line);
  sink.writer()->Commit(summary);
  return r;
}

void WriteRunOutputs(const std::filesystem::path& dir, const Scenario& s, const SimulationResult& r,
                     const SampleRecorder& rec) {
  std::vector<run::UavRole> roles;
  for (int u = 0; u < r.n_uav(); ++u) roles.push_back({s.uavs[u].id, r.slot_number[u] == 0, r.slot_number[u]});
  run::RunFolderWriter w(dir, roles, "WriteRunOutputs()");
  std::vector<run::TrackSample> row(roles.size());
  for (size_t k = 0; k < rec.t_s.size(); ++k) {
    for (int u = 0; u < r.n_uav(); ++u) row[u] = ToTrackSample(rec.t_s[k], rec.at(static_cast<int>(k), u));
    run::WSample ws;
    ws.t_s = rec.t_s[k];
    ws.w_m2 = rec.w_m2[k];
    ws.pi_iterations = rec.pi_iterations[k];
    ws.pi_converged = rec.pi_converged[k];
    ws.pi_delta_chi = rec.pi_delta_chi[k];
    ws.pi_hjb_residual = rec.pi_hjb_residual[k];
    w.Append(rec.t_s[k], row, ws);
  }
  w.Commit(SummaryJson(s, r));
}

}  // namespace uavform
