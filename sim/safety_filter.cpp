#include "sim/safety_filter.hpp"

#include <limits>

#include "sim/small_qp.hpp"

namespace uavform {

double PairBarrierBound(const SafetySpec& s, const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  const double h = p.squaredNorm() - s.min_distance_m * s.min_distance_m;
  return 0.5 * s.tau_v_s *
         (2 * v.squaredNorm() + 2 * (s.alpha1_per_s + s.alpha2_per_s - 1 / s.tau_v_s) * p.dot(v) +
          s.alpha1_per_s * s.alpha2_per_s * h);
}

double PairShare(const SafetySpec& s, int i, int j, int leader) {
  if (i == leader) return s.leader_share;
  if (j == leader) return 1 - s.leader_share;
  return 0.5;
}

SafetyOutput FilterCommands(const SafetySpec& spec, const SafetyInput& in) {
  const int n = static_cast<int>(in.positions_m.size());
  SafetyOutput out;
  out.commands_mps.assign(in.commands_mps.begin(), in.commands_mps.end());
  out.active.assign(n, 0);
  out.infeasible.assign(n, 0);
  const double radius2 = spec.sensing_radius_m * spec.sensing_radius_m;
  std::vector<HalfSpace> hard, pairs;
  for (int i = 0; i < n; ++i) {
    hard.clear();
    pairs.clear();
    if (in.box_mps > 0) {
      for (int a = 0; a < 3; ++a) {
        hard.push_back({Eigen::Vector3d::Unit(a), in.box_mps});
        hard.push_back({-Eigen::Vector3d::Unit(a), in.box_mps});
      }
    }
    const Eigen::Vector3d air = in.cruise_velocity_mps - in.known_wind_mps[i];
    if (air.norm() > 0) {
      const Eigen::Vector3d e = air.normalized();  // -e . dV <= e . (V - W) - v_min - margin
      hard.push_back({-e, e.dot(air) - in.v_min_mps - spec.stall_margin_mps});
    }
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const Eigen::Vector3d p = in.positions_m[i] - in.positions_m[j];
      if (p.squaredNorm() > radius2) continue;
      const Eigen::Vector3d v = in.velocities_mps[i] - in.velocities_mps[j];
      pairs.push_back({-p, PairShare(spec, i, j, in.leader) * PairBarrierBound(spec, p, v)});
    }
    const Eigen::Vector3d& x0 = in.commands_mps[i];
    bool holds = true;
    for (const auto* set : {&hard, &pairs}) {
      for (const HalfSpace& h : *set) holds = holds && h.a.dot(x0) <= h.b;
    }
    if (holds) continue;  // the method's command is safe: unchanged, the common case
    QpResult r = NearestFeasiblePoint(x0, [&] {
      std::vector<HalfSpace> all = hard;
      all.insert(all.end(), pairs.begin(), pairs.end());
      return all;
    }());
    if (!r.feasible) {
      r = LeastViolationPoint(x0, hard, pairs);
      out.infeasible[i] = 1;
      if (!r.feasible) r.x = x0;  // even the box and stall margin conflict: keep the method's command
    }
    out.commands_mps[i] = r.x;
    out.active[i] = (r.x - x0).norm() > 1e-12;
  }
  return out;
}

SlotSpacing ClosestSlots(const std::vector<Eigen::Vector3d>& slots_m) {
  SlotSpacing best{std::numeric_limits<double>::infinity(), -1, -1};
  const int m = static_cast<int>(slots_m.size());
  for (int a = -1; a < m; ++a) {
    for (int b = a + 1; b < m; ++b) {
      const Eigen::Vector3d pa = a < 0 ? Eigen::Vector3d::Zero() : slots_m[a];
      const double d = (pa - slots_m[b]).norm();
      if (d < best.distance_m) best = {d, a, b};
    }
  }
  return best;
}

}  // namespace uavform
