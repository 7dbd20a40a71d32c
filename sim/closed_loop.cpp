#include "sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "sim/atmosphere.hpp"
#include "sim/autopilot.hpp"
#include "sim/baseline_controllers.hpp"
#include "sim/safety_filter.hpp"
#include "sim/arkode_integrator.hpp"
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

FormationDeviation DeviationOf(const Roles& roles, const std::vector<Eigen::Vector3d>& positions) {
  std::vector<Eigen::Vector3d> fp;
  fp.reserve(roles.followers.size());
  for (int u : roles.followers) fp.push_back(positions[u]);
  return ComputeFormationDeviation(positions[roles.leader], fp, roles.offsets_m);
}

// w only, without the allocations of a FormationDeviation: for the output samples.
Eigen::Vector3d WOf(const Roles& roles, const std::vector<Eigen::Vector3d>& positions) {
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < roles.followers.size(); ++i) {
    const Eigen::Vector3d e = positions[roles.leader] - positions[roles.followers[i]] + roles.offsets_m[i];
    w += 0.5 * e.cwiseProduct(e);
  }
  return w;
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

// The closest pair of positions: its distance and the two indices.
struct ClosestPair {
  double distance_m = std::numeric_limits<double>::infinity();
  int a = 0, b = 1;
};
ClosestPair MinPairDistance(const std::vector<Eigen::Vector3d>& p) {
  double best = std::numeric_limits<double>::infinity();
  ClosestPair c;
  for (size_t i = 0; i < p.size(); ++i) {
    for (size_t j = i + 1; j < p.size(); ++j) {
      const double d2 = (p[i] - p[j]).squaredNorm();
      if (d2 < best) best = d2, c.a = static_cast<int>(i), c.b = static_cast<int>(j);
    }
  }
  c.distance_m = std::sqrt(best);
  return c;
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

void SampleRecorder::Record(const FormationSample& s) {
  t_s.push_back(s.t_s);
  samples.insert(samples.end(), s.uavs.begin(), s.uavs.end());
  w_m2.push_back(s.w_m2);
  pi_iterations.push_back(s.pi_iterations);
  pi_converged.push_back(s.pi_converged ? 1 : 0);
  pi_delta_chi.push_back(s.pi_delta_chi);
  pi_hjb_residual.push_back(s.pi_hjb_residual);
}

FormationDeviation FormationDeviationAt(const SampleRecorder& rec, const SimulationResult& r, const Scenario& s, int k) {
  const Roles roles = MakeRoles(r.plan.used, s.slots_m);
  std::vector<Eigen::Vector3d> pos(r.n_uav());
  for (int u = 0; u < r.n_uav(); ++u) {
    const UavState& st = rec.at(k, u).state;
    pos[u] = {st.x_m, st.y_m, st.z_m};
  }
  return DeviationOf(roles, pos);
}

namespace {

// One run of Algorithm 2, as its steps: plan and trim (constructor), then
// per control sample Algorithm 1, the limiter and the new targets
// (ControlStep), integration to the next control or output time (Advance),
// and the output samples (Record).
class ClosedLoopRun {
 public:
  ClosedLoopRun(const Scenario& s, SampleSink* sink, const ProgressFn& progress);
  SimulationResult Finish() &&;
  void Run();

 private:
  bool EnvelopeHolds(double t);
  void InitialState();
  void SampleAir(double t);
  Eigen::Vector3d KnownWind(int u) const;
  AirMotion AirAt(std::span<const double> yy, int u) const;
  void CountSaturationIfPending();
  void ControlStep(double t);
  void Rhs(double t, std::span<const double> yy, std::span<double> ydot);
  void MakeIntegrator();
  void GameCommands(const FormationDeviation& fe);
  std::vector<Eigen::Vector3d> GroundVelocities() const;
  void FilterCommandsForSafety();
  void Record(double t);
  bool Advance(double t_next);
  void UpdatePositions();

  const Scenario& s_;
  SampleSink* sink_;
  const ProgressFn& progress_;
  std::chrono::steady_clock::time_point wall_start_ = std::chrono::steady_clock::now();
  int n_;
  SimulationResult r_;
  Roles roles_;
  Environment env_;
  double cruise_speed_;
  UavInput trim_input_;
  GameWeights weights_;
  Eigen::Vector3d tau_;
  // The air (sim/atmosphere.hpp); none in calm air, where the run is the
  // calm-air model exactly.
  std::unique_ptr<Atmosphere> air_;
  std::vector<Eigen::Vector3d> held_wind_;  // turbulence and gusts at the last control sample

  std::vector<double> y_;
  std::vector<double> abstol_;
  std::unique_ptr<OdeIntegrator> integrator_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<UavSample> uav_samples_;

  // Held commands, updated at every control sample.
  std::vector<FlightPathTarget> target_;
  std::vector<Eigen::Vector3d> dv_raw_, dv_cmd_;
  std::vector<double> safety_change_;  // |the filter's change of dv_cmd_|
  int held_iterations_ = 0;
  bool held_converged_ = false;  // no Algorithm 1 call yet
  double held_delta_chi_ = 0, held_hjb_ = 0;
  SngWarmStart warm_start_;  // the last sample's costates (Chi0Start::kPrevious)

  // Input saturation is counted at every control sample, with the new
  // targets, at the sample's state. That is exactly the integrator's first
  // right-hand side after the restart, so the count is taken there
  // (saturation_pending_) and evaluated separately only if no such call came.
  bool saturation_pending_ = false;

  long iterations_sum_ = 0;
  long control_samples_ = 0;
  long safety_active_ = 0, safety_checks_ = 0;
  long saturated_count_ = 0, saturation_checks_ = 0;
  double t_ = 0;
  double last_recorded_t_ = -std::numeric_limits<double>::infinity();

  // The airframe's rate and the autopilot's command for UAV u in state yy.
  AutopilotOutput Evaluate(std::span<const double> yy, int u, UavStateRate& rate) const {
    const UavState st = StateOf(yy, u);
    rate = air_ ? Dynamics(st, InputOf(yy, u), s_.airframe, env_, AirAt(yy, u)) : Dynamics(st, InputOf(yy, u), s_.airframe, env_);
    return AutopilotCommand(st, rate, target_[u], cruise_speed_, trim_input_, s_.gains, s_.limits);
  }
};

ClosedLoopRun::ClosedLoopRun(const Scenario& s, SampleSink* sink, const ProgressFn& progress)
    : s_(s), sink_(sink), progress_(progress), n_(static_cast<int>(s.uavs.size())) {
  if (n_ < 2) throw std::invalid_argument("RunClosedLoop(): a formation needs at least two UAVs");
  if (std::abs(s.cruise_velocity_mps.z()) > 1e-12) {
    throw std::invalid_argument("RunClosedLoop(): the baseline motion must be level (cruise_velocity_mps z = 0)");
  }
  // Step 1 of Algorithm 2: the task assignment (15).
  r_.plan = PlanTasks(s);
  roles_ = MakeRoles(r_.plan.used, s.slots_m);
  r_.slot_number.assign(n_, 0);
  for (int u = 0; u < n_; ++u) r_.slot_number[u] = u == roles_.leader ? 0 : r_.plan.used.slot_of_uav[u] + 1;

  env_ = s.environment();
  // The cruise airspeed: what the formation's ground velocity needs in the
  // mean wind at the scene's altitude. The trim is for it and for the
  // path's inclination to the air (a descent in an updraft), and the
  // airspeed normalises the speed error (55).
  const Eigen::Vector3d reference_wind =
      s.atmosphere.calm() ? Eigen::Vector3d::Zero() : MeanWind(s.atmosphere.wind, s.altitude_m);
  const Eigen::Vector3d cruise_air_velocity = s.cruise_velocity_mps - reference_wind;
  cruise_speed_ = cruise_air_velocity.norm();
  r_.trim = SolveTrim(cruise_speed_, s.airframe, env_, std::asin(cruise_air_velocity.z() / cruise_speed_));
  trim_input_ = {r_.trim.thrust_N, r_.trim.alpha_rad, 0.0};
  weights_ = s.scaled_weights();
  tau_ = Eigen::Vector3d(s.lag.thrust_s, s.lag.alpha_s, s.lag.sigma_s);

  InitialState();
  target_.resize(n_);
  dv_raw_.assign(n_, Eigen::Vector3d::Zero());
  dv_cmd_.assign(n_, Eigen::Vector3d::Zero());
  safety_change_.assign(n_, 0.0);
  positions_.resize(n_);
  uav_samples_.resize(n_);

  MakeIntegrator();

  // w(0) is a property of the start, whatever happens next.
  UpdatePositions();
  r_.w0_m2 = DeviationOf(roles_, positions_).w_m2;
  r_.start_separation_m = MinPairDistance(positions_).distance_m;
  r_.min_separation_m = std::numeric_limits<double>::infinity();
  if (sink_) sink_->Begin(r_);
}

// Cruise at trim unless the scene says otherwise: each UAV flies at the
// cruise ground velocity, so its air velocity is that less the wind at it.
void ClosedLoopRun::InitialState() {
  const Scenario& s = s_;
  y_.resize(static_cast<size_t>(n_) * kStatesPerUav);
  held_wind_.assign(n_, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> start(n_);
  for (int u = 0; u < n_; ++u) start[u] = s.uavs[u].position_m;
  if (!s.atmosphere.calm()) {
    air_ = std::make_unique<Atmosphere>(s.atmosphere, s.cruise_velocity_mps, s.altitude_m, 1.0 / s.control_rate_hz, start);
    air_->Sample(0.0, start, std::vector<double>(n_, cruise_speed_), held_wind_);
  }
  for (int u = 0; u < n_; ++u) {
    const UavSpec& spec = s.uavs[u];
    const Eigen::Vector3d air_velocity =
        s.cruise_velocity_mps - (air_ ? Eigen::Vector3d(air_->Mean(start[u].z()) + held_wind_[u]) : Eigen::Vector3d::Zero());
    double* p = y_.data() + u * kStatesPerUav;
    p[0] = start[u].x();
    p[1] = start[u].y();
    p[2] = start[u].z();
    p[3] = spec.speed_mps.value_or(air_ ? air_velocity.norm() : cruise_speed_);
    p[4] = spec.gamma_rad.value_or(air_ ? std::asin(std::clamp(air_velocity.z() / air_velocity.norm(), -1.0, 1.0)) : 0.0);
    p[5] = spec.psi_rad.value_or(std::atan2(air_velocity.y(), air_velocity.x()));
    p[6] = trim_input_.thrust_N;
    p[7] = trim_input_.alpha_rad;
    p[8] = trim_input_.sigma_rad;
  }
}

// The wind the autopilot knows of at UAV u: the mean wind (steady and
// shear) at its height, not the turbulence or the gusts.
Eigen::Vector3d ClosedLoopRun::KnownWind(int u) const {
  return air_ ? air_->Mean(y_[u * kStatesPerUav + 2]) : Eigen::Vector3d::Zero();
}

// The air's velocity at UAV u in state yy and its rate along the path: the
// held part is constant between samples, the shear varies with height.
AirMotion ClosedLoopRun::AirAt(std::span<const double> yy, int u) const {
  const double* p = yy.data() + u * kStatesPerUav;
  AirMotion a;
  a.wind_mps = air_->Mean(p[2]) + held_wind_[u];
  const double climb_mps = p[3] * std::sin(p[4]) + a.wind_mps.z();
  a.wind_rate_mps2 = air_->MeanGradient(p[2]) * climb_mps;
  return a;
}

// The turbulence and gusts at control sample t, held until the next. Their
// change is a step of the air: the ground velocity stays, the air velocity
// (V, gamma, psi) takes the difference.
void ClosedLoopRun::SampleAir(double t) {
  if (!air_ || t == 0.0) return;  // the start already holds the air at t = 0
  std::vector<double> airspeeds(n_);
  for (int u = 0; u < n_; ++u) airspeeds[u] = y_[u * kStatesPerUav + 3];
  const std::vector<Eigen::Vector3d> old = held_wind_;
  air_->Sample(t, positions_, airspeeds, held_wind_);
  for (int u = 0; u < n_; ++u) {
    if (held_wind_[u] == old[u]) continue;
    double* p = y_.data() + u * kStatesPerUav;
    const Eigen::Vector3d v = p[3] * Eigen::Vector3d(std::cos(p[4]) * std::cos(p[5]), std::cos(p[4]) * std::sin(p[5]), std::sin(p[4])) +
                              old[u] - held_wind_[u];
    p[3] = v.norm();
    p[4] = std::asin(std::clamp(v.z() / p[3], -1.0, 1.0));
    p[5] += WrapPi(std::atan2(v.y(), v.x()) - p[5]);  // the heading stays unwrapped
  }
}

// The closed loop's right-hand side: every UAV's airframe and autopilot
// with its actuators. The first call at a control sample's state also
// counts the input saturation there (CountSaturationIfPending).
void ClosedLoopRun::Rhs(double t, std::span<const double> yy, std::span<double> ydot) {
  const bool count_saturation = saturation_pending_ && t == t_ && std::equal(yy.begin(), yy.end(), y_.begin());
  for (int u = 0; u < n_; ++u) {
    const UavInput in = InputOf(yy, u);
    UavStateRate rate;
    const AutopilotOutput cmd = Evaluate(yy, u, rate);
    if (count_saturation) saturated_count_ += cmd.saturated;
    double* d = ydot.data() + u * kStatesPerUav;
    d[0] = rate.dx_mps;
    d[1] = rate.dy_mps;
    d[2] = rate.dz_mps;
    d[3] = rate.dV_mps2;
    d[4] = rate.dgamma_radps;
    d[5] = rate.dpsi_radps;
    d[6] = (cmd.command.thrust_N - in.thrust_N) / tau_[0];
    d[7] = (cmd.command.alpha_rad - in.alpha_rad) / tau_[1];
    d[8] = (cmd.command.sigma_rad - in.sigma_rad) / tau_[2];
  }
  if (count_saturation) {
    saturation_checks_ += n_;
    saturation_pending_ = false;
  }
}

// The scene's integrator (CVODE's Adams method, or ARKODE's explicit pair).
// Absolute tolerances: rtol times a typical size per component. The
// actuator outputs get 100x looser ones (1e-5 rad, 0.01 N at rtol 1e-6):
// their errors reach the flight path only through V, gamma and psi, which
// stay under the tight ones (on the paper scenario, 40 % less run time).
void ClosedLoopRun::MakeIntegrator() {
  const double typical[kStatesPerUav] = {100.0, 100.0, 100.0, cruise_speed_, 0.1, 0.1, 1e4, 10.0, 10.0};
  abstol_.resize(y_.size());
  for (size_t i = 0; i < y_.size(); ++i) abstol_[i] = s_.rtol * typical[i % kStatesPerUav];
  auto rhs = [this](double t, std::span<const double> yy, std::span<double> ydot) { Rhs(t, yy, ydot); };
  if (s_.integrator == IntegratorKind::kArkode) {
    ArkodeOptions opt;
    opt.rtol = s_.rtol;
    opt.abs_tol = abstol_;
    integrator_ = std::make_unique<ArkodeIntegrator>(static_cast<int>(y_.size()), rhs, opt, 0.0, y_);
  } else {
    CvodeOptions opt;
    opt.rtol = s_.rtol;
    opt.abs_tol = abstol_;
    integrator_ = std::make_unique<CvodeIntegrator>(static_cast<int>(y_.size()), rhs, opt, 0.0, y_);
  }
}

void ClosedLoopRun::UpdatePositions() {
  for (int u = 0; u < n_; ++u) {
    positions_[u] = Eigen::Vector3d(y_[u * kStatesPerUav], y_[u * kStatesPerUav + 1], y_[u * kStatesPerUav + 2]);
  }
}

// Checks the envelope where the model holds; on a violation sets the status.
bool ClosedLoopRun::EnvelopeHolds(double t) {
  for (int u = 0; u < n_; ++u) {
    const std::string why = EnvelopeViolation(s_, StateOf(y_, u), InputOf(y_, u));
    if (!why.empty()) {
      std::ostringstream m;
      m << "UAV " << s_.uavs[u].id << " left the flight envelope at t = " << t << " s: " << why;
      r_.status = RunStatus::kEnvelopeExit;
      r_.status_message = m.str();
      return false;
    }
  }
  return true;
}

// Algorithm 1 at the present state, then the limiter and the targets.
void ClosedLoopRun::CountSaturationIfPending() {
  if (!saturation_pending_) return;
  for (int u = 0; u < n_; ++u) {
    UavStateRate rate;
    saturated_count_ += Evaluate(y_, u, rate).saturated;
  }
  saturation_checks_ += n_;
  saturation_pending_ = false;
}

// Algorithm 1 at the present state (or a baseline's law), then the limiter,
// the safety filter and the targets.
void ClosedLoopRun::ControlStep(double t) {
  CountSaturationIfPending();  // of the previous sample, if the integrator never ran
  UpdatePositions();
  SampleAir(t);
  const FormationDeviation fe = DeviationOf(roles_, positions_);
  if (!r_.t_converged_s && fe.w_m2.maxCoeff() <= s_.converged_w_m2) r_.t_converged_s = t;
  if (!r_.t_converged_1m2_s && fe.w_m2.maxCoeff() <= 1.0) r_.t_converged_1m2_s = t;
  if (s_.controller.kind == ControllerKind::kSng) {
    GameCommands(fe);
  } else {
    const std::vector<Eigen::Vector3d> v = GroundVelocities();
    dv_raw_ = BaselineCommands(s_.controller, {positions_, v, roles_.leader, roles_.followers, roles_.offsets_m, s_.cruise_velocity_mps});
  }
  for (int u = 0; u < n_; ++u) dv_cmd_[u] = LimitVelocityCommand(dv_raw_[u], s_.limiter);
  if (s_.safety.enabled) FilterCommandsForSafety();
  for (int u = 0; u < n_; ++u) {
    // The commands are over the ground; the autopilot flies the air
    // velocity they need in the wind it knows (the wind triangle).
    target_[u] = DesiredFlightPath(air_ ? Eigen::Vector3d(s_.cruise_velocity_mps - KnownWind(u)) : s_.cruise_velocity_mps, dv_cmd_[u]);
  }
  saturation_pending_ = true;  // at this sample, with the new targets
  if (++control_samples_ > 1) integrator_->Reset(t, y_);  // the held command jumps here
  if (progress_) progress_(t);
}

// Algorithm 1 (the paper's game) into dv_raw_, and its diagnostics.
void ClosedLoopRun::GameCommands(const FormationDeviation& fe) {
  const bool warm = s_.chi0_start == Chi0Start::kPrevious && r_.sng_calls > 0;
  const SngResult sng = SolveSng(fe, weights_, s_.sng, warm ? &warm_start_ : nullptr);
  if (s_.chi0_start == Chi0Start::kPrevious) {
    warm_start_.chi_leader = sng.chi_leader;
    warm_start_.chi_follower = sng.chi_follower;
  }
  ++r_.sng_calls;
  iterations_sum_ += sng.iterations;
  r_.pi_iterations_max = std::max(r_.pi_iterations_max, sng.iterations);
  if (!sng.converged) ++r_.pi_unconverged_calls;
  held_iterations_ = sng.iterations;
  held_converged_ = sng.converged;
  held_delta_chi_ = sng.final_delta_chi;
  held_hjb_ = sng.hjb_residual_max.maxCoeff();
  dv_raw_[roles_.leader] = sng.policy.dv_leader_mps;
  for (size_t j = 0; j < roles_.followers.size(); ++j) dv_raw_[roles_.followers[j]] = sng.policy.dv_follower_mps[j];
}

// Each UAV's velocity over the ground: its air velocity and the wind at it.
std::vector<Eigen::Vector3d> ClosedLoopRun::GroundVelocities() const {
  std::vector<Eigen::Vector3d> v(n_);
  for (int u = 0; u < n_; ++u) {
    const UavState st = StateOf(y_, u);
    v[u] = st.V_mps * Eigen::Vector3d(std::cos(st.gamma_rad) * std::cos(st.psi_rad), std::cos(st.gamma_rad) * std::sin(st.psi_rad),
                                      std::sin(st.gamma_rad));
    if (air_) v[u] += AirAt(y_, u).wind_mps;
  }
  return v;
}

// The safety filter (sim/safety_filter.hpp) on dv_cmd_, counted.
void ClosedLoopRun::FilterCommandsForSafety() {
  const std::vector<Eigen::Vector3d> v = GroundVelocities();
  std::vector<Eigen::Vector3d> known(n_);
  for (int u = 0; u < n_; ++u) known[u] = KnownWind(u);
  SafetyInput in;
  in.positions_m = positions_;
  in.velocities_mps = v;
  in.known_wind_mps = known;
  in.commands_mps = dv_cmd_;
  in.leader = roles_.leader;
  in.cruise_velocity_mps = s_.cruise_velocity_mps;
  in.box_mps = s_.limiter.kind == LimiterKind::kNone ? 0.0 : s_.limiter.dv_max_mps;
  in.v_min_mps = s_.v_min_mps;
  const SafetyOutput out = FilterCommands(s_.safety, in);
  for (int u = 0; u < n_; ++u) safety_change_[u] = (out.commands_mps[u] - dv_cmd_[u]).norm();
  dv_cmd_ = out.commands_mps;
  for (int u = 0; u < n_; ++u) {
    safety_active_ += out.active[u];
    r_.safety_infeasible_samples += out.infeasible[u];
  }
  safety_checks_ += n_;
}

void ClosedLoopRun::Record(double t) {
  UpdatePositions();
  FormationSample fs;
  fs.t_s = t;
  fs.w_m2 = WOf(roles_, positions_);
  fs.pi_iterations = held_iterations_;
  fs.pi_converged = held_converged_;
  fs.pi_delta_chi = held_delta_chi_;
  fs.pi_hjb_residual = held_hjb_;
  for (int u = 0; u < n_; ++u) {
    const Eigen::Vector3d wind = air_ ? AirAt(y_, u).wind_mps : Eigen::Vector3d::Zero();
    uav_samples_[u] = {StateOf(y_, u), InputOf(y_, u), dv_raw_[u], dv_cmd_[u], wind, safety_change_[u]};
  }
  fs.uavs = uav_samples_;
  const ClosestPair sep = MinPairDistance(positions_);
  if (sep.distance_m < r_.min_separation_m) {
    r_.min_separation_m = sep.distance_m;
    r_.min_separation_t_s = t;
    r_.min_separation_pair = {sep.a, sep.b};
  }
  r_.w_final_m2 = fs.w_m2;
  ++r_.output_samples;
  last_recorded_t_ = t;
  if (sink_) sink_->Record(fs);
}

// Integrates to t_next; on a CVODE failure sets the status and returns false.
bool ClosedLoopRun::Advance(double t_next) {
  try {
    integrator_->AdvanceTo(t_next, y_);
    return true;
  } catch (const std::exception& e) {
    // Name the UAV most likely responsible: the slowest or steepest one.
    int worst = 0;
    double worst_margin = std::numeric_limits<double>::infinity();
    for (int u = 0; u < n_; ++u) {
      const UavState st = StateOf(y_, u);
      const double margin = std::min(st.V_mps / s_.v_min_mps, s_.gamma_max_rad / std::max(1e-9, std::abs(st.gamma_rad)));
      if (margin < worst_margin) {
        worst_margin = margin;
        worst = u;
      }
    }
    const UavState st = StateOf(y_, worst);
    std::ostringstream m;
    m << "integration failed after t = " << t_ << " s (UAV " << s_.uavs[worst].id << " nearest the envelope edge: V = "
      << st.V_mps << " m/s, gamma = " << RadToDeg(st.gamma_rad) << " deg): " << e.what();
    r_.status = RunStatus::kIntegratorFailure;
    r_.status_message = m.str();
    return false;
  }
}

void ClosedLoopRun::Run() {
  const double t_end = s_.t_end_s;
  constexpr double kTimeEps = 1e-9;
  // Control samples k / control_rate_hz and output samples m / output_rate_hz
  // up to t_end; t_end itself is always an output time.
  const long n_control = static_cast<long>(std::floor(t_end * s_.control_rate_hz + kTimeEps));
  const long n_output = static_cast<long>(std::floor(t_end * s_.output_rate_hz + kTimeEps));
  long next_control = 0, next_output = 0;
  if (!EnvelopeHolds(0.0)) {
    Record(0.0);
    return;
  }
  for (;;) {
    if (next_control <= n_control && t_ >= next_control / s_.control_rate_hz - kTimeEps) {
      ControlStep(t_);
      ++next_control;
    }
    const bool at_end = t_ >= t_end - kTimeEps;
    if ((next_output <= n_output && t_ >= next_output / s_.output_rate_hz - kTimeEps) ||
        (at_end && last_recorded_t_ < t_end - kTimeEps)) {
      Record(t_);
      if (next_output <= n_output && t_ >= next_output / s_.output_rate_hz - kTimeEps) ++next_output;
    }
    if (at_end) break;
    const double t_next = std::min({next_control <= n_control ? next_control / s_.control_rate_hz : t_end,
                                    next_output <= n_output ? next_output / s_.output_rate_hz : t_end, t_end});
    if (!Advance(t_next)) break;
    t_ = t_next;
    if (!EnvelopeHolds(t_)) break;
  }
  if (r_.status != RunStatus::kCompleted && last_recorded_t_ < t_) Record(t_);
}

SimulationResult ClosedLoopRun::Finish() && {
  CountSaturationIfPending();
  if (r_.min_separation_m == std::numeric_limits<double>::infinity()) r_.min_separation_m = 0;
  r_.t_stop_s = t_;
  r_.pi_iterations_mean = r_.sng_calls ? static_cast<double>(iterations_sum_) / r_.sng_calls : 0.0;
  r_.input_saturation_fraction = saturation_checks_ ? static_cast<double>(saturated_count_) / saturation_checks_ : 0.0;
  r_.safety_active_fraction = safety_checks_ ? static_cast<double>(safety_active_) / safety_checks_ : 0.0;
  r_.integrator_steps = integrator_->num_steps();
  r_.rhs_evals = integrator_->num_rhs_evals();
  r_.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  return std::move(r_);
}

}  // namespace

SimulationResult RunClosedLoop(const Scenario& s, SampleSink* sink, const ProgressFn& progress) {
  ClosedLoopRun run(s, sink, progress);
  run.Run();
  return std::move(run).Finish();
}

}  // namespace uavform
