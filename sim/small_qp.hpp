#pragma once
/// @file small_qp.hpp
/// The nearest point of a polytope in three dimensions: the quadratic
/// program of the safety filter (sim/safety_filter.hpp),
///
///   minimise |x - x0|^2  subject to  a_k . x <= b_k,  k = 1..m,
///
/// solved exactly by the dual active-set method of Goldfarb and Idnani
/// (Math. Programming 27, 1983) for the identity Hessian: start at x0, add
/// the most violated constraint, step in the null space of the active
/// normals until it holds, dropping a constraint whose multiplier would
/// turn negative. At most three normals are active at a time (a fourth
/// would be dependent); the method detects an empty polytope. Small and
/// dense: m is a few dozen, every matrix 3 x 3 or smaller.

#include <Eigen/Core>
#include <vector>

namespace uavform {

/// One half-space a . x <= b.
struct HalfSpace {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  double b = 0;
};

struct QpResult {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  ///< the nearest point (x0 when it is feasible)
  bool feasible = false;                        ///< false: no point satisfies every constraint
  std::vector<int> active;                      ///< indices of the constraints that hold with equality at x
  int iterations = 0;
};

/// The point of {x : a_k . x <= b_k} nearest x0. A constraint with a = 0
/// holds when b >= 0 and makes the set empty otherwise. tol: how far a
/// constraint may be violated and count as holding (absolute, in b's units).
QpResult NearestFeasiblePoint(const Eigen::Vector3d& x0, const std::vector<HalfSpace>& constraints, double tol = 1e-9);

/// When the constraints cannot all hold: the hard ones always, the soft ones
/// relaxed by the smallest common margin s >= 0 that makes the set non-empty
/// (a_k . x <= b_k + s |a_k| for each soft k: the least violation, measured
/// as a distance), and the point of that set nearest x0. With a feasible
/// problem s = 0 and this is NearestFeasiblePoint. violation_m receives s.
/// The hard set must be non-empty (it is refused otherwise: feasible false).
QpResult LeastViolationPoint(const Eigen::Vector3d& x0, const std::vector<HalfSpace>& hard, const std::vector<HalfSpace>& soft,
                             double* violation_m = nullptr, double tol = 1e-9);

}  // namespace uavform
