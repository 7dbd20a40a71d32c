#include "sim/small_qp.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <limits>

namespace uavform {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxIterations = 500;

// The primal step z (in the null space of the active normals) and the dual
// step r for adding normal n: with N the active normals as columns,
// r = (N'N)^-1 N' n and z = n - N r.
void Steps(const std::vector<HalfSpace>& c, const std::vector<int>& active, const Eigen::Vector3d& n, Eigen::Vector3d& z,
           Eigen::VectorXd& r) {
  const int q = static_cast<int>(active.size());
  r.resize(q);
  if (q == 0) {
    z = n;
    return;
  }
  Eigen::Matrix<double, 3, Eigen::Dynamic> N(3, q);
  for (int j = 0; j < q; ++j) N.col(j) = -c[static_cast<size_t>(active[j])].a;
  r = (N.transpose() * N).ldlt().solve(N.transpose() * n);
  // Three independent normals span the space: n is in their span, exactly.
  z = q == 3 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(n - N * r);
}

}  // namespace

QpResult NearestFeasiblePoint(const Eigen::Vector3d& x0, const std::vector<HalfSpace>& c, double tol) {
  QpResult res;
  res.x = x0;
  for (const HalfSpace& h : c) {
    if (h.a.squaredNorm() == 0 && h.b < -tol) return res;  // 0 <= b fails: empty
  }
  // Goldfarb-Idnani with the constraints as n . x >= c, n = -a, c = -b; the
  // multipliers u make x = x0 + sum u_k n_k at every step.
  std::vector<int> active;
  std::vector<double> u;
  Eigen::Vector3d x = x0, z;
  Eigen::VectorXd r;
  while (res.iterations < kMaxIterations) {
    int p = -1;
    double worst = tol;
    for (size_t k = 0; k < c.size(); ++k) {
      if (c[k].a.squaredNorm() == 0 || std::find(active.begin(), active.end(), static_cast<int>(k)) != active.end()) continue;
      const double v = c[k].a.dot(x) - c[k].b;
      if (v > worst) worst = v, p = static_cast<int>(k);
    }
    if (p < 0) {
      res.x = x;
      res.feasible = true;
      res.active = active;
      return res;
    }
    const Eigen::Vector3d n = -c[static_cast<size_t>(p)].a;
    double up = 0;
    for (;;) {
      ++res.iterations;
      Steps(c, active, n, z, r);
      double t1 = kInf;  // the dual step that drops a constraint
      int drop = -1;
      for (int j = 0; j < r.size(); ++j) {
        if (r[j] > 1e-14 && u[static_cast<size_t>(j)] / r[j] < t1) t1 = u[static_cast<size_t>(j)] / r[j], drop = j;
      }
      const bool in_span = z.norm() <= 1e-12 * n.norm();
      const double slack = n.dot(x) + c[static_cast<size_t>(p)].b;  // n . x - c_p < 0 while violated
      const double t2 = in_span ? kInf : -slack / z.dot(n);
      if (in_span && drop < 0) return res;  // the constraint cannot be met with the active ones: empty
      const double t = std::min(t1, t2);
      if (!in_span) x += t * z;
      for (int j = 0; j < r.size(); ++j) u[static_cast<size_t>(j)] -= t * r[j];
      up += t;
      if (t == t2) {
        active.push_back(p);
        u.push_back(up);
        break;
      }
      active.erase(active.begin() + drop);
      u.erase(u.begin() + drop);
      if (res.iterations >= kMaxIterations) break;
    }
  }
  return res;  // not reached for well-posed problems: reported as infeasible
}

QpResult LeastViolationPoint(const Eigen::Vector3d& x0, const std::vector<HalfSpace>& hard, const std::vector<HalfSpace>& soft,
                             double* violation_m, double tol) {
  auto relaxed = [&](double s) {
    std::vector<HalfSpace> all = hard;
    for (const HalfSpace& h : soft) all.push_back({h.a, h.b + s * h.a.norm()});
    return NearestFeasiblePoint(x0, all, tol);
  };
  if (violation_m) *violation_m = 0;
  QpResult r = relaxed(0);
  if (r.feasible) return r;
  if (!NearestFeasiblePoint(x0, hard, tol).feasible) return r;
  double lo = 0, hi = 1;
  while (!relaxed(hi).feasible) {
    lo = hi;
    hi *= 2;
    if (hi > 1e12) return r;
  }
  for (int i = 0; i < 60 && hi - lo > 1e-9 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (relaxed(mid).feasible ? hi : lo) = mid;
  }
  if (violation_m) *violation_m = hi;
  return relaxed(hi);
}

}  // namespace uavform
