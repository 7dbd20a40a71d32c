// sim/small_qp.hpp against brute force: on random problems, every subset of
// at most three constraints is tried as the active set (the KKT point of
// its equalities, kept when it is feasible with multipliers >= 0), and the
// nearest such point is the optimum. The active-set method must find it,
// and must say "empty" exactly when no subset gives a feasible point.

#include "sim/small_qp.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <optional>
#include <algorithm>
#include <random>

namespace uavform {
namespace {

constexpr double kFeasibilityTol = 1e-9;

std::optional<Eigen::Vector3d> BruteForce(const Eigen::Vector3d& x0, const std::vector<HalfSpace>& c) {
  const int m = static_cast<int>(c.size());
  std::optional<Eigen::Vector3d> best;
  // Relative to the point's size: a vertex far out is found with rounding
  // errors that grow with it.
  auto feasible = [&](const Eigen::Vector3d& x) {
    for (const HalfSpace& h : c) {
      if (h.a.dot(x) > h.b + kFeasibilityTol * (1 + h.a.norm() * x.norm())) return false;
    }
    return true;
  };
  auto consider = [&](const std::vector<int>& s) {
    const int q = static_cast<int>(s.size());
    Eigen::MatrixXd A(q, 3);
    Eigen::VectorXd b(q);
    for (int i = 0; i < q; ++i) A.row(i) = c[static_cast<size_t>(s[i])].a.transpose(), b[i] = c[static_cast<size_t>(s[i])].b;
    Eigen::Vector3d x = x0;
    if (q > 0) {
      const Eigen::MatrixXd G = A * A.transpose();
      Eigen::FullPivLU<Eigen::MatrixXd> lu(G);
      if (lu.rank() < q) return;
      const Eigen::VectorXd lambda = lu.solve(A * x0 - b);
      if ((lambda.array() < -1e-10 * (1 + lambda.cwiseAbs().maxCoeff())).any()) return;
      x = x0 - A.transpose() * lambda;
    }
    if (!feasible(x)) return;
    if (!best || (x - x0).norm() < (*best - x0).norm()) best = x;
  };
  consider({});
  for (int i = 0; i < m; ++i) {
    consider({i});
    for (int j = i + 1; j < m; ++j) {
      consider({i, j});
      for (int k = j + 1; k < m; ++k) consider({i, j, k});
    }
  }
  return best;
}

TEST(SmallQp, MatchesBruteForceOnRandomProblems) {
  std::mt19937_64 rng(20261222);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> uniform(-1.5, 2.0);
  std::uniform_int_distribution<int> count(1, 14);
  int feasible = 0, empty = 0, with_active = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const Eigen::Vector3d x0(2 * normal(rng), 2 * normal(rng), 2 * normal(rng));
    // A box |x_i| <= 4, as the safety filter's command limits give, and
    // random half-spaces at distances -1.5 .. 2 from the origin.
    std::vector<HalfSpace> c(static_cast<size_t>(count(rng)));
    for (HalfSpace& h : c) {
      h.a = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
      h.b = uniform(rng) * h.a.norm();
    }
    for (int i = 0; i < 3; ++i) {
      c.push_back({4 * Eigen::Vector3d::Unit(i), 16});
      c.push_back({-Eigen::Vector3d::Unit(i), 4});
    }
    std::shuffle(c.begin(), c.end(), rng);
    const QpResult got = NearestFeasiblePoint(x0, c);
    const std::optional<Eigen::Vector3d> want = BruteForce(x0, c);
    ASSERT_EQ(got.feasible, want.has_value()) << "trial " << trial;
    if (!want) {
      ++empty;
      continue;
    }
    ++feasible;
    with_active += !got.active.empty();
    ASSERT_LT((got.x - *want).norm(), 1e-7 * (1 + want->norm())) << "trial " << trial << ": " << got.x.transpose() << " vs " << want->transpose();
  }
  // The random problems cover all three cases.
  EXPECT_GT(feasible, 500);
  EXPECT_GT(empty, 200);
  EXPECT_GT(with_active, 500);
}

TEST(SmallQp, AFeasibleStartIsItsOwnAnswer) {
  const std::vector<HalfSpace> c = {{{1, 0, 0}, 5}, {{0, -1, 0}, 5}};
  const QpResult r = NearestFeasiblePoint({1, 2, 3}, c);
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.x, Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(r.active.empty());
}

TEST(SmallQp, TheLeastViolationOfTwoOpposedConstraintsIsMidway) {
  // x <= -1 and -x <= -1 (x >= 1) cannot both hold; relaxed by s = 1 they
  // meet at x = 0. A hard box |y| <= 0.5 holds throughout.
  const std::vector<HalfSpace> soft = {{{2, 0, 0}, -2}, {{-1, 0, 0}, -1}};
  const std::vector<HalfSpace> hard = {{{0, 1, 0}, 0.5}, {{0, -1, 0}, 0.5}};
  double s = -1;
  const QpResult r = LeastViolationPoint({3, 2, 1}, hard, soft, &s);
  ASSERT_TRUE(r.feasible);
  EXPECT_NEAR(s, 1.0, 1e-8);
  EXPECT_NEAR(r.x.x(), 0.0, 1e-7);
  EXPECT_NEAR(r.x.y(), 0.5, 1e-9);
  EXPECT_NEAR(r.x.z(), 1.0, 1e-9);
  // A feasible problem has no violation.
  const QpResult f = LeastViolationPoint({0, 0, 0}, hard, {{{1, 0, 0}, 1}}, &s);
  EXPECT_TRUE(f.feasible);
  EXPECT_EQ(s, 0.0);
}

}  // namespace
}  // namespace uavform
