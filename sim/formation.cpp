#include "sim/formation.hpp"

#include <stdexcept>

namespace uavform {

FormationDeviation ComputeFormationDeviation(const Eigen::Vector3d& leader_m,
                                     const std::vector<Eigen::Vector3d>& followers_m,
                                     const std::vector<Eigen::Vector3d>& offsets_m) {
  if (followers_m.size() != offsets_m.size()) {
    throw std::invalid_argument("ComputeFormationDeviation(): one offset per follower is required");
  }
  FormationDeviation f;
  f.b_follower_m.resize(followers_m.size());
  for (size_t i = 0; i < followers_m.size(); ++i) {
    const Eigen::Vector3d e = leader_m - followers_m[i] + offsets_m[i];
    f.w_m2 += 0.5 * e.cwiseProduct(e);
    f.b_leader_m += e;
    f.b_follower_m[i] = -e;
  }
  return f;
}

}  // namespace uavform
