#include "sim/run_output.hpp"

#include "io/atomic_write.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sim/units.hpp"

namespace uavform {
namespace {

// Shortest text that reads back as the same double.
void AppendNumber(std::string& out, double v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.10g", v);
  out.append(buf, n);
}

nlohmann::json Vec(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

nlohmann::json MappingJson(const Scenario& s, const Assignment& a) {
  nlohmann::json m = nlohmann::json::object();
  for (size_t u = 0; u < s.uavs.size(); ++u) {
    m[s.uavs[u].id] = static_cast<int>(u) == a.leader ? 0 : a.slot_of_uav[u] + 1;
  }
  return m;
}

}  // namespace

void WriteRunOutputs(const std::filesystem::path& dir, const Scenario& s, const SimulationResult& r) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output folder " + dir.string() + ": " + ec.message());
  const int n = r.n_uav();

  std::string traj;
  traj.reserve(r.samples.size() * 200);
  traj += kTrajectoryHeader;
  traj += '\n';
  for (size_t k = 0; k < r.t_s.size(); ++k) {
    for (int u = 0; u < n; ++u) {
      const UavSample& x = r.at(static_cast<int>(k), u);
      AppendNumber(traj, r.t_s[k]);
      traj += ',';
      traj += s.uavs[u].id;
      traj += r.slot_number[u] == 0 ? ",leader," : ",follower,";
      traj += std::to_string(r.slot_number[u]);
      for (double v : {x.state.x_m, x.state.y_m, x.state.z_m, x.state.V_mps, x.state.gamma_rad, x.state.psi_rad,
                       x.input.thrust_N, x.input.alpha_rad, x.input.sigma_rad, x.dv_raw_mps.x(), x.dv_raw_mps.y(),
                       x.dv_raw_mps.z(), x.dv_cmd_mps.x(), x.dv_cmd_mps.y(), x.dv_cmd_mps.z()}) {
        traj += ',';
        AppendNumber(traj, v);
      }
      traj += '\n';
    }
  }

  std::string w;
  w += kWHeader;
  w += '\n';
  for (size_t k = 0; k < r.t_s.size(); ++k) {
    AppendNumber(w, r.t_s[k]);
    for (int a = 0; a < 3; ++a) {
      w += ',';
      AppendNumber(w, r.w_m2[k][a]);
    }
    w += ',' + std::to_string(r.pi_iterations[k]) + ',' + std::to_string(static_cast<int>(r.pi_converged[k])) + ',';
    AppendNumber(w, r.pi_delta_chi[k]);
    w += ',';
    AppendNumber(w, r.pi_hjb_residual[k]);
    w += '\n';
  }

  nlohmann::json j;
  j["scene"] = s.name;
  j["description"] = s.description;
  j["status"] = ToString(r.status);
  j["status_message"] = r.status_message;
  j["t_stop_s"] = r.t_stop_s;
  j["leader"] = s.uavs[r.plan.used.leader].id;
  j["assignment"] = MappingJson(s, r.plan.used);
  j["assignment_cost_m"] = r.plan.used.cost_m;
  j["assignment_pinned"] = r.plan.pinned;
  j["assignment_solver"] = r.plan.solver;
  j["optimal_leader"] = s.uavs[r.plan.optimal.leader].id;
  j["optimal_assignment"] = MappingJson(s, r.plan.optimal);
  j["optimal_assignment_cost_m"] = r.plan.optimal.cost_m;
  j["slots_m"] = nlohmann::json::array();
  for (const auto& d : s.slots_m) j["slots_m"].push_back(Vec(d));
  j["w0_m2"] = Vec(r.w0_m2);
  j["converged_w_m2"] = s.converged_w_m2;
  j["t_converged_s"] = r.t_converged_s ? nlohmann::json(*r.t_converged_s) : nlohmann::json(nullptr);
  j["w_final_m2"] = r.w_m2.empty() ? nlohmann::json(nullptr) : Vec(r.w_m2.back());
  j["min_separation_m"] = r.min_separation_m;
  j["min_separation_t_s"] = r.min_separation_t_s;
  j["trim"] = {{"alpha_deg", RadToDeg(r.trim.alpha_rad)},
               {"thrust_N", r.trim.thrust_N},
               {"V_mps", r.trim.V_mps},
               {"residual_mps2", r.trim.residual}};
  j["pi_iterations"] = {{"mean", r.pi_iterations_mean}, {"max", r.pi_iterations_max}};
  j["pi_unconverged_calls"] = r.pi_unconverged_calls;
  j["sng_calls"] = r.sng_calls;
  j["input_saturation_fraction"] = r.input_saturation_fraction;
  j["input_limits"] = {{"thrust_min_N", s.limits.thrust_min_N},
                       {"thrust_max_N", s.limits.thrust_max_N},
                       {"alpha_min_deg", RadToDeg(s.limits.alpha_min_rad)},
                       {"alpha_max_deg", RadToDeg(s.limits.alpha_max_rad)},
                       {"bank_max_deg", RadToDeg(s.limits.sigma_max_rad)}};
  j["relative_frame"] = {{"origin_m", Vec(s.relative_origin_m)}, {"velocity_mps", Vec(s.cruise_velocity_mps)}};
  j["airframe"] = {{"length_m", s.airframe.length_m}, {"semi_span_m", s.airframe.semi_span_m}};
  j["scene_source"] = s.source;
  j["settings"] = {{"q_leader", Vec(s.weights.q_leader)},     {"r_leader", Vec(s.weights.r_leader)},
                   {"q_follower", Vec(s.weights.q_follower)}, {"r_follower", Vec(s.weights.r_follower)},
                   {"c", Vec(s.weights.c)},                   {"d", Vec(s.weights.d)},
                   {"weight_scale", s.weight_scale},          {"chi0", Vec(s.sng.chi0)},
                   {"tolerance", s.sng.tolerance},            {"max_iterations", s.sng.max_iterations},
                   {"limiter", ToString(s.limiter.kind)},                      {"dv_max_mps", s.limiter.dv_max_mps},
                   {"kp", Vec(s.gains.kp)},                   {"kd", Vec(s.gains.kd)},
                   {"actuator_tau_s", Vec(Eigen::Vector3d(s.lag.thrust_s, s.lag.alpha_s, s.lag.sigma_s))},
                   {"altitude_m", s.altitude_m},              {"cruise_velocity_mps", Vec(s.cruise_velocity_mps)}};
  j["t_end_s"] = s.t_end_s;
  j["control_rate_hz"] = s.control_rate_hz;
  j["output_rate_hz"] = s.output_rate_hz;
  j["wall_time_s"] = r.wall_time_s;
  j["cvode"] = {{"steps", r.cvode_steps}, {"rhs_evals", r.rhs_evals}};

  // The summary goes last: its presence marks a complete run folder.
  io::WriteFileAtomic(dir / "trajectory.csv", traj, "WriteRunOutputs()");
  io::WriteFileAtomic(dir / "w.csv", w, "WriteRunOutputs()");
  io::WriteFileAtomic(dir / "summary.json", j.dump(2) + "\n", "WriteRunOutputs()");
}

}  // namespace uavform
