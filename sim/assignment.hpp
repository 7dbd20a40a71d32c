#pragma once
/// @file assignment.hpp
/// Task assignment, Zhu & Wu problem (15): choose the leader s_k and the
/// follower-to-slot mapping n_i that minimise the total displacement
///
///   R = sum_i || X_{s_k}(t0) + d_i - X_{n_i}(t0) ||_2 .
///
/// Two exact solvers:
///  - SolveAssignmentExhaustive(): the paper's enumeration of every leader
///    and every injective map of the N - 1 followers into the M slots,
///    N M!/(M - N + 1)! choices ((N+1)! with N followers and as many slots).
///    It counts them first and refuses above kExhaustiveMaxCases.
///  - SolveAssignmentPolynomial(): for each leader candidate a rectangular
///    linear assignment (Hungarian method with potentials, O(N^2 M)) of the
///    followers to the slots; leaders are visited in order of a lower bound
///    and pruned once the bound reaches the best cost. O(N^3 M) worst case.
/// Slots may outnumber followers (some stay empty); fewer slots is an error.
/// Every solver throws std::invalid_argument for a non-finite position or
/// slot offset, or one whose distances overflow (above about 1e154 m).

#include <Eigen/Core>
#include <vector>

namespace uavform {

/// Most leader/mapping choices SolveAssignmentExhaustive() enumerates:
/// 10! = 3 628 800 (10 UAVs and 9 slots; about 0.1 s).
inline constexpr double kExhaustiveMaxCases = 3628800.0;

/// The exhaustive search's count of choices, N M!/(M - N + 1)! for N UAVs and
/// M >= N - 1 slots (0 if M < N - 1). A double: exact up to 2^53, and the
/// order of magnitude beyond (64 UAVs and 64 slots: 1.3e89).
double ExhaustiveAssignmentCases(int n_uavs, int n_slots);

struct Assignment {
  int leader = -1;                 ///< index into the UAV list
  std::vector<int> slot_of_uav;    ///< per UAV: -1 for the leader, else slot index 0..M-1
  double cost_m = 0;               ///< total displacement R
  /// The work of SolveAssignmentExhaustive: complete leader and mapping
  /// choices it evaluated (at most ExhaustiveAssignmentCases; fewer where a
  /// partial sum already exceeds the best). 0 from the other solvers.
  long cases_evaluated = 0;
};

/// R for a given leader and mapping. Throws if the mapping is inconsistent.
double AssignmentCost(const std::vector<Eigen::Vector3d>& positions_m,
                      const std::vector<Eigen::Vector3d>& slots_m, const Assignment& a);

/// Exhaustive search. Throws std::invalid_argument above kExhaustiveMaxCases
/// choices, naming the count and the polynomial solver. Ties go to the first
/// leader and the lexicographically first mapping.
Assignment SolveAssignmentExhaustive(const std::vector<Eigen::Vector3d>& positions_m,
                                     const std::vector<Eigen::Vector3d>& slots_m);

/// Exact polynomial solver.
Assignment SolveAssignmentPolynomial(const std::vector<Eigen::Vector3d>& positions_m,
                                     const std::vector<Eigen::Vector3d>& slots_m);

/// The best follower-to-slot mapping for a given leader (one linear assignment).
Assignment SolveAssignmentForLeader(const std::vector<Eigen::Vector3d>& positions_m,
                                    const std::vector<Eigen::Vector3d>& slots_m, int leader);

/// Minimum-cost assignment of rows to distinct columns of a rows x cols cost
/// matrix (row-major), rows <= cols. Returns the column of each row. Throws
/// std::invalid_argument for a non-finite cost.
std::vector<int> SolveLinearAssignment(const std::vector<double>& cost, int rows, int cols);

}  // namespace uavform
