#include "sim/assignment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace uavform {
namespace {

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}

void CheckVectors(const char* where, const std::vector<Eigen::Vector3d>& positions_m,
                  const std::vector<Eigen::Vector3d>& slots_m) {
  for (size_t u = 0; u < positions_m.size(); ++u) {
    if (!positions_m[u].allFinite()) {
      throw std::invalid_argument(std::string(where) + ": UAV " + std::to_string(u) + " has a non-finite position " +
                                  Vec(positions_m[u]));
    }
  }
  for (size_t j = 0; j < slots_m.size(); ++j) {
    if (!slots_m[j].allFinite()) {
      throw std::invalid_argument(std::string(where) + ": slot " + std::to_string(j) + " has a non-finite offset " +
                                  Vec(slots_m[j]));
    }
  }
}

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
  CheckVectors(where, positions_m, slots_m);
}

// Cost matrix of followers (all UAVs but the leader, in index order) to
// slots. Finite input can still overflow in the norm.
std::vector<double> FollowerSlotCost(const char* where, const std::vector<Eigen::Vector3d>& positions_m,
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
      const double c = (positions_m[leader] + slots_m[j] - positions_m[follower_uav[i]]).norm();
      if (!std::isfinite(c)) {
        throw std::invalid_argument(std::string(where) + ": the distance from UAV " + std::to_string(follower_uav[i]) +
                                    " to slot " + std::to_string(j) + " with leader " + std::to_string(leader) +
                                    " overflows; positions and slot offsets must stay below 1e154 m");
      }
      cost[i * m + j] = c;
    }
  }
  return cost;
}

// Depth-first enumeration of the injective maps of followers i.. into the
// unused slots, in lexicographic order of (slot of follower 0, 1, ...). Costs
// are distances (>= 0), so a partial sum that already reaches the best total
// cannot lead to a strictly better map and its subtree is skipped; the
// result, ties included, is that of the full enumeration.
struct MapSearch {
  const std::vector<double>& cost;
  int nf, m;
  std::vector<int> map, best_map;
  std::vector<char> used;
  double best = std::numeric_limits<double>::infinity();
  long evaluated = 0;  // complete mappings reached

  void Visit(int i, double partial) {
    if (partial >= best) return;
    if (i == nf) {
      ++evaluated;
      if (partial < best) {
        best = partial;
        best_map = map;
      }
      return;
    }
    for (int j = 0; j < m; ++j) {
      if (used[j]) continue;
      used[j] = 1;
      map[i] = j;
      Visit(i + 1, partial + cost[static_cast<size_t>(i) * m + j]);
      used[j] = 0;
    }
  }
};

}  // namespace

double ExhaustiveAssignmentCases(int n_uavs, int n_slots) {
  if (n_uavs < 1 || n_slots < n_uavs - 1) return 0.0;
  double maps = 1.0;  // M (M-1) ... (M - N + 2): injective maps of N - 1 followers
  for (int i = 0; i < n_uavs - 1; ++i) maps *= static_cast<double>(n_slots - i);
  return static_cast<double>(n_uavs) * maps;
}

double AssignmentCost(const std::vector<Eigen::Vector3d>& positions_m,
                      const std::vector<Eigen::Vector3d>& slots_m, const Assignment& a) {
  const int n = static_cast<int>(positions_m.size());
  if (a.leader < 0 || a.leader >= n || static_cast<int>(a.slot_of_uav.size()) != n) {
    throw std::invalid_argument("AssignmentCost(): assignment does not match the UAV list");
  }
  CheckVectors("AssignmentCost()", positions_m, slots_m);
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
  if (!std::isfinite(r)) {
    throw std::invalid_argument("AssignmentCost(): the total displacement overflows; positions and slot offsets must stay "
                                "below 1e154 m");
  }
  return r;
}

Assignment SolveAssignmentExhaustive(const std::vector<Eigen::Vector3d>& positions_m,
                                     const std::vector<Eigen::Vector3d>& slots_m) {
  CheckProblem("SolveAssignmentExhaustive()", positions_m, slots_m);
  const int n = static_cast<int>(positions_m.size());
  const int m = static_cast<int>(slots_m.size());
  const double cases = ExhaustiveAssignmentCases(n, m);
  if (cases > kExhaustiveMaxCases) {
    std::ostringstream msg;
    msg.precision(cases < 1e15 ? 16 : 3);
    msg << "SolveAssignmentExhaustive(): " << n << " UAVs and " << m << " slots make " << cases
        << " leader and mapping choices (N M!/(M-N+1)!), above the exhaustive limit of "
        << static_cast<long>(kExhaustiveMaxCases)
        << "; use the polynomial solver (scene key assignment.solver = \"polynomial\")";
    throw std::invalid_argument(msg.str());
  }
  Assignment best;
  best.cost_m = std::numeric_limits<double>::infinity();
  std::vector<int> follower_uav;
  for (int k = 0; k < n; ++k) {
    const std::vector<double> cost = FollowerSlotCost("SolveAssignmentExhaustive()", positions_m, slots_m, k, follower_uav);
    const int nf = static_cast<int>(follower_uav.size());
    MapSearch search{cost, nf, m, std::vector<int>(nf), {}, std::vector<char>(m, 0), best.cost_m};
    search.Visit(0, 0.0);
    best.cases_evaluated += search.evaluated;
    if (search.best < best.cost_m) {
      best.cost_m = search.best;
      best.leader = k;
      best.slot_of_uav.assign(n, -1);
      for (int i = 0; i < nf; ++i) best.slot_of_uav[follower_uav[i]] = search.best_map[i];
    }
  }
  return best;
}

std::vector<int> SolveLinearAssignment(const std::vector<double>& cost, int rows, int cols) {
  if (rows > cols || static_cast<int>(cost.size()) != rows * cols) {
    throw std::invalid_argument("SolveLinearAssignment(): need rows <= cols and a rows x cols matrix");
  }
  for (size_t k = 0; k < cost.size(); ++k) {
    if (!std::isfinite(cost[k])) {
      std::ostringstream msg;
      msg << "SolveLinearAssignment(): cost[" << k / cols << "][" << k % cols << "] is not finite (" << cost[k] << ")";
      throw std::invalid_argument(msg.str());
    }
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
  const std::vector<double> cost = FollowerSlotCost("SolveAssignmentForLeader()", positions_m, slots_m, leader, follower_uav);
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
    const std::vector<double> cost = FollowerSlotCost("SolveAssignmentPolynomial()", positions_m, slots_m, k, follower_uav);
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
