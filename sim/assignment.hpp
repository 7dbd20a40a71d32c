#pragma once
/// @file assignment.hpp
/// Task assignment, Zhu & Wu problem (15): choose the leader s_k and the
/// follower-to-slot mapping n_i that minimise the total displacement
///
///   R = sum_i || X_{s_k}(t0) + d_i - X_{n_i}(t0) ||_2 .
///
/// Two exact solvers:
///  - SolveAssignmentExhaustive(): the paper's enumeration of all (N+1)!
///    leader/permutation choices. Refuses above kExhaustiveMaxUavs UAVs.
///  - SolveAssignmentPolynomial(): for each leader candidate a rectangular
///    linear assignment (Hungarian method with potentials, O(N^2 M)) of the
///    followers to the slots; leaders are visited in order of a lower bound
///    and pruned once the bound reaches the best cost. O(N^4) worst case.
/// Slots may outnumber followers (some stay empty); fewer slots is an error.

#include <Eigen/Core>
#include <vector>

namespace uavform {

/// Largest group SolveAssignmentExhaustive() accepts: 10! = 3.6e6 choices.
inline constexpr int kExhaustiveMaxUavs = 10;

struct Assignment {
  int leader = -1;                 ///< index into the UAV list
  std::vector<int> slot_of_uav;    ///< per UAV: -1 for the leader, else slot index 0..M-1
  double cost_m = 0;               ///< total displacement R
};

/// R for a given leader and mapping. Throws if the mapping is inconsistent.
double AssignmentCost(const std::vector<Eigen::Vector3d>& positions_m,
                      const std::vector<Eigen::Vector3d>& slots_m, const Assignment& a);

/// Exhaustive search. Throws std::invalid_argument above kExhaustiveMaxUavs.
Assignment SolveAssignmentExhaustive(const std::vector<Eigen::Vector3d>& positions_m,
                                     const std::vector<Eigen::Vector3d>& slots_m);

/// Exact polynomial solver.
Assignment SolveAssignmentPolynomial(const std::vector<Eigen::Vector3d>& positions_m,
                                     const std::vector<Eigen::Vector3d>& slots_m);

/// The best follower-to-slot mapping for a given leader (one linear assignment).
Assignment SolveAssignmentForLeader(const std::vector<Eigen::Vector3d>& positions_m,
                                    const std::vector<Eigen::Vector3d>& slots_m, int leader);

/// Minimum-cost assignment of rows to distinct columns of a rows x cols cost
/// matrix (row-major), rows <= cols. Returns the column of each row.
std::vector<int> SolveLinearAssignment(const std::vector<double>& cost, int rows, int cols);

}  // namespace uavform
