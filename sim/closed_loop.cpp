#include "sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "sim/autopilot.hpp"
#include "sim/cvode_integrator.hpp"
#include "sim/formation.hpp"
#include "sim/sng.hpp"
#include "sim/units.hpp"

namespace uavform {
namespace {

UavState StateOf(std::span<const double> y, int u) {
  const double* p = y.data() + u * kStatesPerUav;
  return {p[0], p[1], p[2], p[3], p[4], p[5]};
}

UavInput InputOf(std::span<const double> y, int u) {
  const double* p = y.data() + u * kStatesPerUav;
  return {p[6], p[7], p[8]};
}

// Leader and followers as index lists, with each follower's slot offset.
struct Roles {
  int leader = -1;
  std::vector<int> followers;
  std::vector<Eigen::Vector3d> offsets_m;
};

Roles MakeRoles(const Assignment& a, const std::vector<Eigen::Vector3d>& slots_m) {
  Roles r;
  r.leader = a.leader;
  for (int u = 0; u < static_cast<int>(a.slot_of_uav.size()); ++u) {
    if (u == a.leader) continue;
    r.followers.push_back(u);
    r.offsets_m.push_back(slots_m[a.slot_of_uav[u]]);
  }
  return r;
}

FormationError ErrorOf(const Roles& roles, const std::vector<Eigen::Vector3d>& positions) {
  std::vector<Eigen::Vector3d> fp;
  fp.reserve(roles.followers.size());
  for (int u : roles.followers) fp.push_back(positions[u]);
  return ComputeFormationError(positions[roles.leader], fp, roles.offsets_m);
}

// Checks the envelope where the model holds; returns an empty string if fine.
// Called at every output sample, so the stream is only built for a message.
std::string EnvelopeViolation(const Scenario& s, const UavState& st, const UavInput& in) {
  const double vals[] = {st.x_m, st.y_m, st.z_m, st.V_mps, st.gamma_rad, st.psi_rad,
                         in.thrust_N, in.alpha_rad, in.sigma_rad};
  for (double v : vals) {
    if (!std::isfinite(v)) return "the state is no longer finite";
  }
  if (st.V_mps < s.v_min_mps) {
    std::ostringstream m;
    m << "airspeed " << st.V_mps << " m/s fell below v_min_mps = " << s.v_min_mps;
    return m.str();
  }
  if (std::abs(st.gamma_rad) > s.gamma_max_rad) {
    std::ostringstream m;
    m << "flight-path inclination " << RadToDeg(st.gamma_rad) << " deg exceeds gamma_max_deg = "
      << RadToDeg(s.gamma_max_rad) << " (the point-mass model is singular at 90 deg)";
    return m.str();
  }
  return {};
}

double MinPairDistance(const std::vector<Eigen::Vector3d>& p) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < p.size(); ++i) {
    for (size_t j = i + 1; j < p.size(); ++j) best = std::min(best, (p[i] - p[j]).squaredNorm());
  }
  return std::sqrt(best);
}

}  // namespace

const char* ToString(RunStatus s) {
  switch (s) {
    case RunStatus::kCompleted: return "completed";
    case RunStatus::kEnvelopeExit: return "envelope_exit";
    case RunStatus::kIntegratorFailure: return "integrator_failure";
  }
  return "unknown";
}

FormationError FormationErrorAt(const SimulationResult& r, const Scenario& s, int k) {
  const Roles roles = MakeRoles(r.plan.used, s.slots_m);
  std::vector<Eigen::Vector3d> pos(r.n_uav());
  for (int u = 0; u < r.n_uav(); ++u) {
    const UavState& st = r.at(k, u).state;
    pos[u] = {st.x_m, st.y_m, st.z_m};
  }
  return ErrorOf(roles, pos);
}

SimulationResult RunClosedLoop(const Scenario& s, const ProgressFn& progress) {
  const auto wall_start = std::chrono::steady_clock::now();
  const int n = static_cast<int>(s.uavs.size());
  if (n < 2) throw std::invalid_argument("RunClosedLoop(): a formation needs at least two UAVs");
  if (std::abs(s.cruise_velocity_mps.z()) > 1e-12) {
    throw std::invalid_argument("RunClosedLoop(): the baseline motion must be level (cruise_velocity_mps z = 0)");
  }
  SimulationResult r;
  r.plan = PlanTasks(s);
  const Roles roles = MakeRoles(r.plan.used, s.slots_m);
  r.slot_number.assign(n, 0);
  for (int u = 0; u < n; ++u) r.slot_number[u] = u == roles.leader ? 0 : r.plan.used.slot_of_uav[u] + 1;

  const Environment env = s.environment();
  const double cruise_speed = s.cruise_velocity_mps.norm();
  const double cruise_heading = std::atan2(s.cruise_velocity_mps.y(), s.cruise_velocity_mps.x());
  r.trim = SolveTrim(cruise_speed, s.airframe, env);
  const UavInput trim_input{r.trim.thrust_N, r.trim.alpha_rad, 0.0};
  const GameWeights weights = s.scaled_weights();

  // Initial state: cruise at trim unless the scene says otherwise.
  std::vector<double> y(static_cast<size_t>(n) * kStatesPerUav);
  for (int u = 0; u < n; ++u) {
    const UavSpec& spec = s.uavs[u];
    double* p = y.data() + u * kStatesPerUav;
    p[0] = spec.position_m.x();
    p[1] = spec.position_m.y();
    p[2] = spec.position_m.z();
    p[3] = spec.speed_mps.value_or(cruise_speed);
    p[4] = spec.gamma_rad.value_or(0.0);
    p[5] = spec.psi_rad.value_or(cruise_heading);
    p[6] = trim_input.thrust_N;
    p[7] = trim_input.alpha_rad;
    p[8] = trim_input.sigma_rad;
  }

  // Held commands, updated at every control sample.
  std::vector<FlightPathTarget> target(n);
  std::vector<Eigen::Vector3d> dv_raw(n, Eigen::Vector3d::Zero()), dv_cmd(n, Eigen::Vector3d::Zero());
  int held_iterations = 0;
  bool held_converged = true;
  double held_delta_chi = 0, held_hjb = 0;

  const Eigen::Vector3d tau(s.lag.thrust_s, s.lag.alpha_s, s.lag.sigma_s);
  // The airframe's rate and the autopilot's command for UAV u in state yy.
  auto evaluate = [&](std::span<const double> yy, int u, UavStateRate& rate) {
    const UavState st = StateOf(yy, u);
    rate = Dynamics(st, InputOf(yy, u), s.airframe, env);
    return AutopilotCommand(st, rate, target[u], cruise_speed, trim_input, s.gains, s.limits);
  };
  auto rhs = [&](double, std::span<const double> yy, std::span<double> ydot) {
    for (int u = 0; u < n; ++u) {
      const UavInput in = InputOf(yy, u);
      UavStateRate rate;
      const AutopilotOutput cmd = evaluate(yy, u, rate);
      double* d = ydot.data() + u * kStatesPerUav;
      d[0] = rate.dx_mps;
      d[1] = rate.dy_mps;
      d[2] = rate.dz_mps;
      d[3] = rate.dV_mps2;
      d[4] = rate.dgamma_radps;
      d[5] = rate.dpsi_radps;
      d[6] = (cmd.command.thrust_N - in.thrust_N) / tau[0];
      d[7] = (cmd.command.alpha_rad - in.alpha_rad) / tau[1];
      d[8] = (cmd.command.sigma_rad - in.sigma_rad) / tau[2];
    }
  };

  // Absolute tolerances: rtol times a typical size per component. The
  // actuator outputs get 100x looser ones (1e-5 rad, 0.01 N at rtol 1e-6):
  // their errors reach the flight path only through V, gamma and psi, which
  // stay under the tight ones. On the paper scenario this cut the run time
  // by about 40 % (161 ms to 99 ms for 40 s when measured).
  const double typical[kStatesPerUav] = {100.0, 100.0, 100.0, cruise_speed, 0.1, 0.1, 1e4, 10.0, 10.0};
  std::vector<double> abstol(y.size());
  for (size_t i = 0; i < y.size(); ++i) abstol[i] = s.rtol * typical[i % kStatesPerUav];
  CvodeOptions opt;
  opt.rtol = s.rtol;
  opt.abs_tol = abstol;
  opt.half_bandwidth = kStatesPerUav - 1;
  CvodeIntegrator integrator(static_cast<int>(y.size()), rhs, opt, 0.0, y);

  std::vector<Eigen::Vector3d> positions(n);
  auto update_positions = [&] {
    for (int u = 0; u < n; ++u) positions[u] = Eigen::Vector3d(y[u * kStatesPerUav], y[u * kStatesPerUav + 1],
                                                               y[u * kStatesPerUav + 2]);
  };

  const long n_control = static_cast<long>(std::floor(s.t_end_s * s.control_rate_hz + 1e-9));
  const long n_output = static_cast<long>(std::floor(s.t_end_s * s.output_rate_hz + 1e-9));
  r.t_s.reserve(n_output + 2);
  r.samples.reserve(static_cast<size_t>(n_output + 2) * n);
  long next_control = 0, next_output = 0;
  long iterations_sum = 0;
  long saturated_count = 0, saturation_checks = 0;
  r.min_separation_m = std::numeric_limits<double>::infinity();
  double t = 0.0;

  auto record = [&](double tt) {
    update_positions();
    r.t_s.push_back(tt);
    for (int u = 0; u < n; ++u) {
      r.samples.push_back({StateOf(y, u), InputOf(y, u), dv_raw[u], dv_cmd[u]});
    }
    r.w_m2.push_back(ErrorOf(roles, positions).w_m2);
    r.pi_iterations.push_back(held_iterations);
    r.pi_converged.push_back(held_converged ? 1 : 0);
    r.pi_delta_chi.push_back(held_delta_chi);
    r.pi_hjb_residual.push_back(held_hjb);
    const double sep = MinPairDistance(positions);
    if (sep < r.min_separation_m) {
      r.min_separation_m = sep;
      r.min_separation_t_s = tt;
    }
  };

  auto check_envelope = [&](double tt) -> bool {
    for (int u = 0; u < n; ++u) {
      const std::string why = EnvelopeViolation(s, StateOf(y, u), InputOf(y, u));
      if (!why.empty()) {
        std::ostringstream m;
        m << "UAV " << s.uavs[u].id << " left the flight envelope at t = " << tt << " s: " << why;
        r.status = RunStatus::kEnvelopeExit;
        r.status_message = m.str();
        return false;
      }
    }
    return true;
  };

  bool ok = check_envelope(0.0);
  while (ok) {
    const double t_control = next_control / s.control_rate_hz;
    const double t_output = next_output / s.output_rate_hz;
    if (next_control <= n_control && t >= t_control - 1e-9) {
      // Algorithm 1 at the present state, then the limiter and the targets.
      update_positions();
      const FormationError fe = ErrorOf(roles, positions);
      if (next_control == 0) r.w0_m2 = fe.w_m2;
      if (!r.t_converged_s && fe.w_m2.maxCoeff() <= s.converged_w_m2) r.t_converged_s = t;
      const SngResult sng = SolveSng(fe, weights, s.sng);
      ++r.sng_calls;
      iterations_sum += sng.iterations;
      r.pi_iterations_max = std::max(r.pi_iterations_max, sng.iterations);
      if (!sng.converged) ++r.pi_unconverged_calls;
      held_iterations = sng.iterations;
      held_converged = sng.converged;
      held_delta_chi = sng.final_delta_chi;
      held_hjb = sng.hjb_residual_max.maxCoeff();
      dv_raw[roles.leader] = sng.policy.dv_leader_mps;
      for (size_t j = 0; j < roles.followers.size(); ++j) dv_raw[roles.followers[j]] = sng.policy.dv_follower_mps[j];
      for (int u = 0; u < n; ++u) {
        dv_cmd[u] = LimitVelocityCommand(dv_raw[u], s.limiter);
        target[u] = DesiredFlightPath(s.cruise_velocity_mps, dv_cmd[u]);
      }
      // Input saturation at this sample, with the new targets.
      for (int u = 0; u < n; ++u) {
        UavStateRate rate;
        saturated_count += evaluate(y, u, rate).saturated;
        ++saturation_checks;
      }
      if (next_control > 0) {
        // CVodeReInit() zeroes CVODE's counters; keep the totals here.
        r.cvode_steps += integrator.num_steps();
        r.rhs_evals += integrator.num_rhs_evals();
        integrator.Reset(t, y);
      }
      ++next_control;
      if (progress) progress(t);
    }
    if (next_output <= n_output && t >= t_output - 1e-9) {
      record(t);
      ++next_output;
    }
    if (next_output > n_output && next_control > n_control) break;
    const double t_next = std::min(next_control <= n_control ? next_control / s.control_rate_hz : s.t_end_s,
                                   next_output <= n_output ? next_output / s.output_rate_hz : s.t_end_s);
    try {
      integrator.AdvanceTo(t_next, y);
    } catch (const std::exception& e) {
      // Name the UAV most likely responsible: the slowest or steepest one.
      int worst = 0;
      double worst_margin = std::numeric_limits<double>::infinity();
      for (int u = 0; u < n; ++u) {
        const UavState st = StateOf(y, u);
        const double margin = std::min(st.V_mps / s.v_min_mps, s.gamma_max_rad / std::max(1e-9, std::abs(st.gamma_rad)));
        if (margin < worst_margin) {
          worst_margin = margin;
          worst = u;
        }
      }
      const UavState st = StateOf(y, worst);
      std::ostringstream m;
      m << "integration failed after t = " << t << " s (UAV " << s.uavs[worst].id << " nearest the envelope edge: V = "
        << st.V_mps << " m/s, gamma = " << RadToDeg(st.gamma_rad) << " deg): " << e.what();
      r.status = RunStatus::kIntegratorFailure;
      r.status_message = m.str();
      break;
    }
    t = t_next;
    ok = check_envelope(t);
  }
  if (r.status != RunStatus::kCompleted && (r.t_s.empty() || r.t_s.back() < t)) record(t);
  if (r.min_separation_m == std::numeric_limits<double>::infinity()) r.min_separation_m = 0;
  r.t_stop_s = t;
  r.pi_iterations_mean = r.sng_calls ? static_cast<double>(iterations_sum) / r.sng_calls : 0.0;
  r.input_saturation_fraction = saturation_checks ? static_cast<double>(saturated_count) / saturation_checks : 0.0;
  r.cvode_steps += integrator.num_steps();
  r.rhs_evals += integrator.num_rhs_evals();
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return r;
}

}  // namespace uavform
