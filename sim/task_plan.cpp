#include "sim/task_plan.hpp"

#include <stdexcept>

namespace uavform {
namespace {

// The exhaustive search is the paper's method and is used by the "auto"
// solver up to this many leader/mapping choices (8! = 40 320: 8 UAVs and 7
// slots, under a millisecond); above it the polynomial solver is exact and
// far faster.
constexpr double kAutoExhaustiveMaxCases = 40320.0;

int IndexOf(const Scenario& s, const std::string& id) {
  for (size_t i = 0; i < s.uavs.size(); ++i) {
    if (s.uavs[i].id == id) return static_cast<int>(i);
  }
  throw std::invalid_argument("PlanTasks(): pinned UAV '" + id + "' is not in the scene");
}

}  // namespace

TaskPlan PlanTasks(const Scenario& s) {
  std::vector<Eigen::Vector3d> positions;
  for (const UavSpec& u : s.uavs) positions.push_back(u.position_m);
  TaskPlan plan;
  const double cases = ExhaustiveAssignmentCases(static_cast<int>(positions.size()), static_cast<int>(s.slots_m.size()));
  const bool exhaustive = s.solver == AssignmentSolver::kExhaustive ||
                          (s.solver == AssignmentSolver::kAuto && cases <= kAutoExhaustiveMaxCases);
  plan.solver = exhaustive ? "exhaustive" : "polynomial";
  plan.optimal = exhaustive ? SolveAssignmentExhaustive(positions, s.slots_m)
                            : SolveAssignmentPolynomial(positions, s.slots_m);
  plan.used = plan.optimal;
  if (!s.pinned_leader) {
    if (!s.pinned_slots.empty()) throw std::invalid_argument("PlanTasks(): pinned slots need a pinned leader");
    return plan;
  }
  plan.pinned = true;
  Assignment a;
  a.leader = IndexOf(s, *s.pinned_leader);
  a.slot_of_uav.assign(positions.size(), -1);
  if (s.pinned_slots.empty()) {
    // Leader pinned only: the best mapping for that leader.
    a = SolveAssignmentForLeader(positions, s.slots_m, a.leader);
  } else {
    for (const auto& [id, slot] : s.pinned_slots) a.slot_of_uav[IndexOf(s, id)] = slot;
    for (size_t u = 0; u < positions.size(); ++u) {
      if (static_cast<int>(u) != a.leader && a.slot_of_uav[u] < 0) {
        throw std::invalid_argument("PlanTasks(): follower '" + s.uavs[u].id + "' has no pinned slot");
      }
    }
    if (a.slot_of_uav[a.leader] != -1) {
      throw std::invalid_argument("PlanTasks(): the pinned leader '" + *s.pinned_leader + "' also has a pinned slot");
    }
  }
  a.cost_m = AssignmentCost(positions, s.slots_m, a);  // also checks that slots are distinct
  plan.used = a;
  return plan;
}

}  // namespace uavform
