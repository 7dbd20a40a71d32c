// Fuzz harness: scene text through the parser and validation, then what a
// run does before its first integration step: the task assignment (15), the
// trim, the formation error (13)-(14), the first Algorithm 1 call, the
// limiter, the flight-path targets (52)-(54), and one evaluation of the
// dynamics and the auxiliary controller (55)-(56) per UAV (the first
// right-hand side CVODE would see).
//
// Promised: ParseScene throws SceneError and nothing else. Past the parser,
// PlanTasks, SolveTrim and SolveSng may still refuse a scene with a
// std::exception (the scene ranges make those scene errors); with
// UAVFORM_FUZZ_STRICT=1 in the environment such a refusal, and a non-finite
// Algorithm 1 command, are findings too (to list what the ranges miss).

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fuzz_util.hpp"
#include "sim/airframe.hpp"
#include "sim/autopilot.hpp"
#include "sim/formation.hpp"
#include "sim/scene_file.hpp"
#include "sim/sng.hpp"
#include "sim/task_plan.hpp"

namespace {

using namespace uavform;

bool Strict() {
  static const bool strict = [] {
    const char* s = std::getenv("UAVFORM_FUZZ_STRICT");
    return s && *s == '1';
  }();
  return strict;
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Everything after the parser, up to the first right-hand side.
void FirstControlStep(const Scenario& s) {
  const int n = static_cast<int>(s.uavs.size());
  // RunClosedLoop's own preconditions.
  if (n < 2 || std::abs(s.cruise_velocity_mps.z()) > 1e-12) return;
  // The exhaustive search is (N+1)! work: keep each input fast; the
  // polynomial solver covers larger groups.
  if (n > 8 && s.solver != AssignmentSolver::kPolynomial) return;

  const TaskPlan plan = PlanTasks(s);
  const Assignment& a = plan.used;
  if (a.leader < 0 || a.leader >= n || static_cast<int>(a.slot_of_uav.size()) != n) {
    uavform::fuzz::Finding("PlanTasks returned an inconsistent assignment");
  }
  const Environment env = s.environment();
  const double cruise_speed = s.cruise_velocity_mps.norm();
  const Trim trim = SolveTrim(cruise_speed, s.airframe, env);

  std::vector<Eigen::Vector3d> followers, offsets;
  std::vector<int> follower_uav;
  for (int u = 0; u < n; ++u) {
    if (u == a.leader) continue;
    const int slot = a.slot_of_uav[u];
    if (slot < 0 || slot >= static_cast<int>(s.slots_m.size())) {
      uavform::fuzz::Finding("PlanTasks gave UAV " + std::to_string(u) + " slot " + std::to_string(slot));
    }
    followers.push_back(s.uavs[u].position_m);
    offsets.push_back(s.slots_m[slot]);
    follower_uav.push_back(u);
  }
  const FormationDeviation fe = ComputeFormationDeviation(s.uavs[a.leader].position_m, followers, offsets);
  const SngResult sng = SolveSng(fe, s.scaled_weights(), s.sng);
  if (sng.policy.dv_follower_mps.size() != followers.size()) uavform::fuzz::Finding("SolveSng: wrong number of followers");

  const double heading = std::atan2(s.cruise_velocity_mps.y(), s.cruise_velocity_mps.x());
  const UavInput trim_input{trim.thrust_N, trim.alpha_rad, 0.0};
  for (int u = 0; u < n; ++u) {
    Eigen::Vector3d dv = sng.policy.dv_leader_mps;
    for (size_t j = 0; j < follower_uav.size(); ++j) {
      if (follower_uav[j] == u) dv = sng.policy.dv_follower_mps[j];
    }
    if (Strict() && !Finite(dv)) uavform::fuzz::Finding("Algorithm 1 gave a non-finite command");
    const Eigen::Vector3d cmd = LimitVelocityCommand(dv, s.limiter);
    const FlightPathTarget target = DesiredFlightPath(s.cruise_velocity_mps, cmd);
    const UavSpec& spec = s.uavs[u];
    const UavState st{spec.position_m.x(), spec.position_m.y(), spec.position_m.z(),
                      spec.speed_mps.value_or(cruise_speed), spec.gamma_rad.value_or(0.0), spec.psi_rad.value_or(heading)};
    const UavStateRate rate = Dynamics(st, trim_input, s.airframe, env);
    AutopilotCommand(st, rate, target, cruise_speed, trim_input, s.gains, s.limits);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Scenario s;
  try {
    s = ParseScene(text, "fuzz.toml");
  } catch (const SceneError&) {
    return 0;  // the promised rejection
  } catch (...) {
    uavform::fuzz::Finding("ParseScene threw something other than SceneError: " + uavform::fuzz::CurrentExceptionText());
  }
  try {
    FirstControlStep(s);
  } catch (const std::exception& e) {
    if (Strict()) uavform::fuzz::Finding(std::string("a parsed scene was refused past the parser: ") + e.what());
  } catch (...) {
    uavform::fuzz::Finding("a solver threw something other than a std::exception");
  }
  return 0;
}
