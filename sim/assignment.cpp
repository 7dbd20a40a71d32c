#include "sim/assignment.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace uavform {
namespace {

void CheckProblem(const char* where, const std::vector<Eigen::Vector3d>& positions_m,
                  const std::vector<Eigen::Vector3d>& slots_m) {
  if (positions_m.empty()) {
    throw std::invalid_argument(std::string(where) + ": no UAVs to assign");
  }
  if (slots_m.size() + 1 < positions_m.size()) {
    std::ostringstream msg;
    msg << where << ": " << slots_m.size() << " slots for " << positions_m.size() - 1
        << " followers; every follower needs a slot";
    throw std::invalid_argument(msg.str());
  }
}

// Cost matrix of followers (all UAVs but the leader, in index order) to slots.
std::vector<double> FollowerSlotCost(const std::vector<Eigen::Vector3d>& positions_m,
                                     const std::vector<Eigen::Vector3d>& slots_m, int leader,
                                     std::vector<int>& follower_uav) {
  const int n = static_cast<int>(positions_m.size());
  const int m = static_cast<int>(slots_m.size());
  follower_uav.clear();
  for (int u = 0; u < n; ++u) {
    if (u != leader) follower_uav.push_back(u);
  }
  std::vector<double> cost(follower_uav.size() * m);
  for (size_t i = 0; i < follower_uav.size(); ++i) {
    for (int j = 0; j < m; ++j) {
      cost[i * m + j] = (positions_m[leader] + slots_m[j] - positions_m[follower_uav[i]]).norm();
    }
  }
  return cost;
}

}  // namespace

double AssignmentCost(const std::vector<Eigen::Vector3d>& positions_m,
                      const std::vector<Eigen::Vector3d>& slots_m, const Assignment& a) {
  const int n = static_cast<int>(positions_m.size());
  if (a.leader < 0 || a.leader >= n || static_cast<int>(a.slot_of_uav.size()) != n) {
    throw std::invalid_argument("AssignmentCost(): assignment does not match the UAV list");
  }
  std::vector<bool> used(slots_m.size(), false);
  double r = 0;
  for (int u = 0; u < n; ++u) {
    const int s = a.slot_of_uav[u];
    if (u == a.leader) {
      if (s != -1) throw std::invalid_argument("AssignmentCost(): the leader must not hold a slot");
      continue;
    }
    if (s < 0 || s >= static_cast<int>(slots_m.size()) || used[s]) {
      throw std::invalid_argument("AssignmentCost(): follower " + std::to_string(u) +
                                  " has a missing or repeated slot");
    }
    used[s] = true;
    r += (positions_m[a.leader] + slots_m[s] - positions_m[u]).norm();
  }
  return r;
}

Assignment SolveAssignmentExhaustive(const std::vector<Eigen::Vector3d>& positions_m,
                                     const std::vector<Eigen::Vector3d>& slots_m) {
  CheckProblem("SolveAssignmentExhaustive()", positions_m, slots_m);
  const int n = static_cast<int>(positions_m.size());
  if (n > kExhaustiveMaxUavs) {
    std::ostringstream msg;
    msg << "SolveAssignmentExhaustive(): " << n << " UAVs exceed the exhaustive limit of " << kExhaustiveMaxUavs
        << " ((N+1)! choices); use the polynomial solver (scene key assignment.solver = \"polynomial\")";
    throw std::invalid_argument(msg.str());
  }
  const int m = static_cast<int>(slots_m.size());
  Assignment best;
  best.cost_m = std::numeric_limits<double>::infinity();
  std::vector<int> follower_uav;
  for (int k = 0; k < n; ++k) {
    const std::vector<double> cost = FollowerSlotCost(positions_m, slots_m, k, follower_uav);
    const int nf = static_cast<int>(follower_uav.size());
    // Enumerate every injective map of followers to slots: permutations of the
    // slot list, of which the first nf entries are used. With m > nf each
    // mapping appears (m - nf)! times; skip the repeats by requiring the unused
    // tail to be sorted.
    std::vector<int> perm(m);
    std::iota(perm.begin(), perm.end(), 0);
    do {
      if (!std::is_sorted(perm.begin() + nf, perm.end())) continue;
      double r = 0;
      for (int i = 0; i < nf; ++i) r += cost[i * m + perm[i]];
      if (r < best.cost_m) {
        best.cost_m = r;
        best.leader = k;
        best.slot_of_uav.assign(n, -1);
        for (int i = 0; i < nf; ++i) best.slot_of_uav[follower_uav[i]] = perm[i];
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
  }
  return best;
}

std::vector<int> SolveLinearAssignment(const std::vector<double>& cost, int rows, int cols) {
  if (rows > cols || static_cast<int>(cost.size()) != rows * cols) {
    throw std::invalid_argument("SolveLinearAssignment(): need rows <= cols and a rows x cols matrix");
  }
  // Hungarian method with row/column potentials (Kuhn-Munkres, shortest
  // augmenting paths), 1-based internally; p[j] is the row matched to column j.
  const double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(rows + 1, 0.0), v(cols + 1, 0.0), minv(cols + 1);
  std::vector<int> p(cols + 1, 0), way(cols + 1, 0);
  std::vector<char> used(cols + 1);
  for (int i = 1; i <= rows; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = kInf;
      int j1 = 0;
      const double* row = &cost[(i0 - 1) * cols];
      for (int j = 1; j <= cols; ++j) {
        if (used[j]) continue;
        const double cur = row[j - 1] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= cols; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of_row(rows, -1);
  for (int j = 1; j <= cols; ++j) {
    if (p[j] != 0) col_of_row[p[j] - 1] = j - 1;
  }
  return col_of_row;
}

Assignment SolveAssignmentForLeader(const std::vector<Eigen::Vector3d>& positions_m,
                                    const std::vector<Eigen::Vector3d>& slots_m, int leader) {
  CheckProblem("SolveAssignmentForLeader()", positions_m, slots_m);
  const int n = static_cast<int>(positions_m.size());
  const int m = static_cast<int>(slots_m.size());
  if (leader < 0 || leader >= n) throw std::invalid_argument("SolveAssignmentForLeader(): leader index out of range");
  std::vector<int> follower_uav;
  const std::vector<double> cost = FollowerSlotCost(positions_m, slots_m, leader, follower_uav);
  const std::vector<int> col = SolveLinearAssignment(cost, n - 1, m);
  Assignment a;
  a.leader = leader;
  a.slot_of_uav.assign(n, -1);
  for (int i = 0; i + 1 < n; ++i) {
    a.cost_m += cost[i * m + col[i]];
    a.slot_of_uav[follower_uav[i]] = col[i];
  }
  return a;
}

Assignment SolveAssignmentPolynomial(const std::vector<Eigen::Vector3d>& positions_m,
                                     const std::vector<Eigen::Vector3d>& slots_m) {
  CheckProblem("SolveAssignmentPolynomial()", positions_m, slots_m);
  const int n = static_cast<int>(positions_m.size());
  const int m = static_cast<int>(slots_m.size());
  // Lower bound per leader: every follower goes to its nearest slot. Visiting
  // leaders in bound order lets the search stop once no bound can win.
  std::vector<std::pair<double, int>> order;
  std::vector<int> follower_uav;
  for (int k = 0; k < n; ++k) {
    const std::vector<double> cost = FollowerSlotCost(positions_m, slots_m, k, follower_uav);
    double lb = 0;
    for (int i = 0; i + 1 < n; ++i) {
      lb += *std::min_element(cost.begin() + i * m, cost.begin() + (i + 1) * m);
    }
    order.emplace_back(lb, k);
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  Assignment best;
  best.cost_m = std::numeric_limits<double>::infinity();
  for (const auto& [lb, k] : order) {
    if (lb >= best.cost_m) break;
    Assignment a = SolveAssignmentForLeader(positions_m, slots_m, k);
    if (a.cost_m < best.cost_m) best = std::move(a);
  }
  return best;
}

}  // namespace uavform
