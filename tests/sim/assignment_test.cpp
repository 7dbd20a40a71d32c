#include "sim/assignment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include "sim/task_plan.hpp"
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
  // 11 UAVs, 10 slots: 11 * 10! = 39 916 800 cases.
  const auto pos = RandomPoints(rng, 11, 50.0);
  const auto slots = RandomPoints(rng, 10, 30.0);
  try {
    SolveAssignmentExhaustive(pos, slots);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "SolveAssignmentExhaustive(): 11 UAVs and 10 slots make 39916800 leader and mapping choices "
              "(N M!/(M-N+1)!), above the exhaustive limit of 3628800; use the polynomial solver "
              "(scene key assignment.solver = \"polynomial\")");
  }
}

// The count of leader/mapping choices, from its definition: N leaders times
// the injective maps of N - 1 followers into M slots, M!/(M - N + 1)!.
TEST(Assignment, ExhaustiveCasesAreLeadersTimesInjectiveMaps) {
  EXPECT_EQ(ExhaustiveAssignmentCases(7, 6), 7.0 * 720.0);           // the paper: 7!
  EXPECT_EQ(ExhaustiveAssignmentCases(2, 13), 2.0 * 13.0);           // one follower, 13 slots
  EXPECT_EQ(ExhaustiveAssignmentCases(3, 5), 3.0 * 5.0 * 4.0);
  EXPECT_EQ(ExhaustiveAssignmentCases(10, 9), 3628800.0);            // 10!
  EXPECT_GT(ExhaustiveAssignmentCases(64, 64), 1e88);                // 64!, finite in a double
}

// "auto" decides on the count of choices, not on the UAV count: 3 UAVs and
// 200 slots (3 * 200 * 199 = 119 400 choices) go polynomial, 8 UAVs and 7
// slots (8! = 40 320) are still enumerated, 8 UAVs and 8 slots (322 560) not.
TEST(Assignment, AutoSolverGoesPolynomialWhenTheCountIsLarge) {
  std::mt19937 rng(8);
  auto plan = [&](int n, int m) {
    Scenario s;
    s.slots_m = RandomPoints(rng, m, 30.0);
    for (const auto& p : RandomPoints(rng, n, 40.0)) s.uavs.push_back({"u" + std::to_string(s.uavs.size()), p, {}, {}, {}});
    return PlanTasks(s).solver;
  };
  EXPECT_EQ(plan(3, 200), "polynomial");
  EXPECT_EQ(plan(8, 7), "exhaustive");
  EXPECT_EQ(plan(8, 8), "polynomial");
  EXPECT_EQ(plan(2, 1000), "exhaustive");  // 2000 choices
}

// The exhaustive search enumerates the injective maps of the followers only:
// N M! / (M - N + 1)! cases, for two UAVs and 12 slots 2 * 12 = 24 (all 12
// slots permuted would be 2 * 12! = 958 million). Its work is counted.
TEST(Assignment, ExhaustiveVisitsOnlyTheInjectiveMapsOfTheFollowers) {
  std::mt19937 rng(12);
  const auto pos = RandomPoints(rng, 2, 40.0);
  const auto slots = RandomPoints(rng, 12, 30.0);
  const Assignment e = SolveAssignmentExhaustive(pos, slots);
  EXPECT_EQ(ExhaustiveAssignmentCases(2, 12), 24.0);
  EXPECT_GE(e.cases_evaluated, 1);
  EXPECT_LE(e.cases_evaluated, 24);
  // Three UAVs and 5 slots: 3 * 5 * 4 = 60 cases at most.
  const Assignment f = SolveAssignmentExhaustive(RandomPoints(rng, 3, 40.0), RandomPoints(rng, 5, 30.0));
  EXPECT_EQ(ExhaustiveAssignmentCases(3, 5), 60.0);
  EXPECT_LE(f.cases_evaluated, 60);
  EXPECT_GE(f.cases_evaluated, 3);  // at least one complete mapping per leader
  EXPECT_NEAR(e.cost_m, SolveAssignmentPolynomial(pos, slots).cost_m, kCostTol);
  // With many more slots than followers both solvers still agree.
  for (int rep = 0; rep < 20; ++rep) {
    const int n = 2 + rep % 4;
    const auto p = RandomPoints(rng, n, 40.0);
    const auto d = RandomPoints(rng, n + 4 + rep % 5, 30.0);
    ASSERT_NEAR(SolveAssignmentExhaustive(p, d).cost_m, SolveAssignmentPolynomial(p, d).cost_m, kCostTol) << rep;
  }
}

// Non-finite and overflowing input is a clear error in every solver. A slot
// offset of [30, 1e308, 0] makes every cost infinite: no mapping would ever
// be kept, and the simulator would read slot_of_uav of leader -1.
TEST(Assignment, NonFiniteOrOverflowingInputIsAClearErrorInEverySolver) {
  auto pos = test::PaperPositions();
  auto slots = test::PaperSlots();
  slots[0] = {30.0, 1e308, 0.0};
  auto message = [&](auto&& solve) -> std::string {
    try {
      solve();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(no std::invalid_argument)";
  };
  const std::string overflow = ": the distance from UAV 1 to slot 0 with leader 0 overflows; positions and slot "
                               "offsets must stay below 1e154 m";
  EXPECT_EQ(message([&] { SolveAssignmentExhaustive(pos, slots); }), "SolveAssignmentExhaustive()" + overflow);
  EXPECT_EQ(message([&] { SolveAssignmentPolynomial(pos, slots); }), "SolveAssignmentPolynomial()" + overflow);
  EXPECT_EQ(message([&] { SolveAssignmentForLeader(pos, slots, 0); }), "SolveAssignmentForLeader()" + overflow);
  slots = test::PaperSlots();
  pos[2].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message([&] { SolveAssignmentExhaustive(pos, slots); }),
            "SolveAssignmentExhaustive(): UAV 2 has a non-finite position [29.06, nan, 484.28]");
  pos = test::PaperPositions();
  slots[5].x() = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(message([&] { SolveAssignmentPolynomial(pos, slots); }),
            "SolveAssignmentPolynomial(): slot 5 has a non-finite offset [-inf, -20, 0]");
  EXPECT_EQ(message([&] {
              Assignment a;
              a.leader = 3;
              a.slot_of_uav = {1, 0, 5, -1, 3, 4, 2};
              AssignmentCost(pos, slots, a);
            }),
            "AssignmentCost(): slot 5 has a non-finite offset [-inf, -20, 0]");
  EXPECT_EQ(message([&] { SolveLinearAssignment({1.0, std::numeric_limits<double>::infinity()}, 1, 2); }),
            "SolveLinearAssignment(): cost[0][1] is not finite (inf)");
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
