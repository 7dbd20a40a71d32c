#include "sim/baseline_controllers.hpp"

namespace uavform {

const char* ToString(ControllerKind k) {
  switch (k) {
    case ControllerKind::kSng: return "sng";
    case ControllerKind::kPdSlot: return "pd_slot";
    case ControllerKind::kConsensus: return "consensus";
  }
  return "unknown";
}

std::vector<Eigen::Vector3d> BaselineCommands(const ControllerSpec& spec, const BaselineInput& in) {
  std::vector<Eigen::Vector3d> dv(in.positions_m.size(), Eigen::Vector3d::Zero());
  const Eigen::Vector3d& p0 = in.positions_m[static_cast<size_t>(in.leader)];
  const Eigen::Vector3d& v0 = in.velocities_mps[static_cast<size_t>(in.leader)];
  const double k = spec.gain_per_s;
  const size_t m = in.followers.size();
  // The consensus law's coupling: sum_j (xi_i - xi_j) over the other followers.
  Eigen::Vector3d xi_sum = Eigen::Vector3d::Zero();
  for (size_t f = 0; f < m; ++f) xi_sum += in.positions_m[static_cast<size_t>(in.followers[f])] - in.offsets_m[f];
  for (size_t f = 0; f < m; ++f) {
    const int u = in.followers[f];
    const Eigen::Vector3d& p = in.positions_m[static_cast<size_t>(u)];
    Eigen::Vector3d v_c;
    if (spec.kind == ControllerKind::kPdSlot) {
      v_c = v0 + k * (p0 + in.offsets_m[f] - p);
    } else {
      const Eigen::Vector3d xi = p - in.offsets_m[f];
      const Eigen::Vector3d coupling = static_cast<double>(m) * xi - xi_sum;  // sum over j != i of (xi_i - xi_j)
      v_c = v0 - k * (coupling + (xi - p0));
    }
    dv[static_cast<size_t>(u)] = v_c - in.cruise_velocity_mps;
  }
  return dv;
}

}  // namespace uavform
