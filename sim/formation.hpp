#pragma once
/// @file formation.hpp
/// Formation deviation w of a leader-follower group (the paper calls it the
/// formation error), Zhu & Wu equations (13)-(14).
///
/// Per follower i with desired offset d_i from the leader:
///   e_i = X_0 - X_i + d_i                       (zero when the slot is reached)
///   w   = 1/2 sum_i e_i o e_i                   (per axis, m^2)          (13)
///   dw/dt = B_0 dV_0 + sum_i B_i dV_i,
///   B_0 = diag(sum_i e_i),  B_i = -diag(e_i)                            (14)
/// Only differences of positions enter, so any frame that moves at the common
/// cruise velocity gives the same w; dV is the velocity relative to cruise.
/// All B are diagonal and are stored as their diagonals.

#include <Eigen/Core>
#include <vector>

namespace uavform {

/// The deviation w and the input matrices of (14), per axis: a quantity, not
/// an exception.
struct FormationDeviation {
  Eigen::Vector3d w_m2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_leader_m = Eigen::Vector3d::Zero();       ///< diagonal of B_0
  std::vector<Eigen::Vector3d> b_follower_m;                  ///< diagonals of B_i
};

/// leader_m: X_0; followers_m[i]: X_i; offsets_m[i]: d_i of follower i's slot.
FormationDeviation ComputeFormationDeviation(const Eigen::Vector3d& leader_m,
                                     const std::vector<Eigen::Vector3d>& followers_m,
                                     const std::vector<Eigen::Vector3d>& offsets_m);

}  // namespace uavform
