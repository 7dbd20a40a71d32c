#include "sim/assignment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "test_util.hpp"

namespace uavform {
namespace {

constexpr double kCostTol = 1e-9;  // m; both solvers sum the same norms
constexpr double kPaperTol = 0.01;  // m; the paper prints two decimals

std::vector<Eigen::Vector3d> RandomPoints(std::mt19937& rng, int n, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread);
  std::vector<Eigen::Vector3d> p(n);
  for (auto& v : p) v = {u(rng), u(rng), 0.3 * u(rng)};
  return p;
}

TEST(Assignment, PaperOptimumAndPaperMapping) {
  const auto pos = test::PaperPositions();
  const auto slots = test::PaperSlots();
  const Assignment opt = SolveAssignmentExhaustive(pos, slots);
  EXPECT_EQ(opt.leader, 3);  // s4
  EXPECT_NEAR(opt.cost_m, 138.96, kPaperTol);
  // The paper's mapping: s1->2, s2->1, s3->6, s5->4, s6->5, s7->3 (0-based below).
  Assignment paper;
  paper.leader = 3;
  paper.slot_of_uav = {1, 0, 5, -1, 3, 4, 2};
  EXPECT_NEAR(AssignmentCost(pos, slots, paper), 147.36, kPaperTol);
  // The optimum differs from the paper's only in s1 and s2 (paper-notes section 1).
  EXPECT_EQ(opt.slot_of_uav, (std::vector<int>{0, 1, 5, -1, 3, 4, 2}));
}

TEST(Assignment, ExhaustiveMatchesPolynomialOnRandomScenes) {
  std::mt19937 rng(20250616);
  int scenes = 0;
  for (int n = 2; n <= 8; ++n) {
    for (int rep = 0; rep < 32; ++rep) {
      const int extra_slots = rep % 3 == 0 ? 1 : 0;  // also rectangular problems
      const auto pos = RandomPoints(rng, n, 40.0);
      const auto slots = RandomPoints(rng, n - 1 + extra_slots, 30.0);
      const Assignment e = SolveAssignmentExhaustive(pos, slots);
      const Assignment p = SolveAssignmentPolynomial(pos, slots);
      ASSERT_NEAR(e.cost_m, p.cost_m, kCostTol) << "n = " << n << " rep = " << rep;
      EXPECT_NEAR(AssignmentCost(pos, slots, p), p.cost_m, kCostTol);
      EXPECT_NEAR(AssignmentCost(pos, slots, e), e.cost_m, kCostTol);
      ++scenes;
    }
  }
  EXPECT_GE(scenes, 200);
}

TEST(Assignment, LinearAssignmentMatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  for (int rep = 0; rep < 100; ++rep) {
    const int rows = 1 + rep % 6, cols = rows + rep % 3;
    std::vector<double> c(rows * cols);
    for (auto& x : c) x = u(rng);
    const std::vector<int> col = SolveLinearAssignment(c, rows, cols);
    double got = 0;
    for (int i = 0; i < rows; ++i) got += c[i * cols + col[i]];
    std::vector<int> perm(cols);
    std::iota(perm.begin(), perm.end(), 0);
    double best = 1e300;
    do {
      double s = 0;
      for (int i = 0; i < rows; ++i) s += c[i * cols + perm[i]];
      best = std::min(best, s);
    } while (std::next_permutation(perm.begin(), perm.end()));
    ASSERT_NEAR(got, best, 1e-9) << "rep " << rep;
  }
}

TEST(Assignment, ExhaustiveRefusesLargeGroupsAndNamesTheOtherSolver) {
  std::mt19937 rng(1);
  const auto pos = RandomPoints(rng, kExhaustiveMaxUavs + 1, 50.0);
  const auto slots = RandomPoints(rng, kExhaustiveMaxUavs, 30.0);
  try {
    SolveAssignmentExhaustive(pos, slots);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("polynomial"), std::string::npos) << e.what();
  }
}

TEST(Assignment, PolynomialHandles200Uavs) {
  std::mt19937 rng(200);
  const auto pos = RandomPoints(rng, 200, 400.0);
  const auto slots = RandomPoints(rng, 199, 150.0);
  const Assignment p = SolveAssignmentPolynomial(pos, slots);
  EXPECT_NEAR(AssignmentCost(pos, slots, p), p.cost_m, 1e-6);
  // No leader can beat it: compare with every leader's own optimum, computed
  // independently of the pruning.
  for (int k = 0; k < 200; k += 17) {
    EXPECT_LE(p.cost_m, SolveAssignmentForLeader(pos, slots, k).cost_m + 1e-6);
  }
}

TEST(Assignment, FewerSlotsThanFollowersIsAnError) {
  const auto pos = test::PaperPositions();
  auto slots = test::PaperSlots();
  slots.pop_back();
  EXPECT_THROW(SolveAssignmentPolynomial(pos, slots), std::invalid_argument);
  EXPECT_THROW(SolveAssignmentExhaustive(pos, slots), std::invalid_argument);
}

}  // namespace
}  // namespace uavform
