// sim/safety_filter.hpp: the barrier's half-space against the derivation
// written out here, a filtered head-on encounter under the tracking-lag
// model it assumes (the unfiltered one collides), the responsibility split,
// and the infeasible case.

#include "sim/safety_filter.hpp"

#include <gtest/gtest.h>

#include <random>

namespace uavform {
namespace {

TEST(SafetyFilter, TheHalfSpaceIsTheSecondOrderBarrierUnderTheLagModel) {
  // h = |p|^2 - D^2, dh/dt = 2 p.v, d2h/dt2 = 2 |v|^2 + 2 p.(a_i - a_j) with
  // a = (V + dV - v) / tau: the barrier condition d2h + (a1 + a2) dh + a1 a2 h
  // equals (2 / tau) (b + p.(dV_i - dV_j)), so it holds exactly when
  // -p.(dV_i - dV_j) <= b.
  SafetySpec s;
  s.alpha1_per_s = 1.5;
  s.alpha2_per_s = 2.5;
  s.tau_v_s = 0.8;
  s.min_distance_m = 6;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 5);
  const Eigen::Vector3d V(30, 0, 0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d p(n(rng), n(rng), n(rng)), vi = V + Eigen::Vector3d(n(rng), n(rng), n(rng)),
        vj = V + Eigen::Vector3d(n(rng), n(rng), n(rng)), dvi(n(rng), n(rng), n(rng)), dvj(n(rng), n(rng), n(rng));
    const Eigen::Vector3d v = vi - vj;
    const Eigen::Vector3d ai = (V + dvi - vi) / s.tau_v_s, aj = (V + dvj - vj) / s.tau_v_s;
    const double h = p.squaredNorm() - s.min_distance_m * s.min_distance_m, dh = 2 * p.dot(v),
                 d2h = 2 * v.squaredNorm() + 2 * p.dot(ai - aj);
    const double barrier = d2h + (s.alpha1_per_s + s.alpha2_per_s) * dh + s.alpha1_per_s * s.alpha2_per_s * h;
    const double b = PairBarrierBound(s, p, v);
    EXPECT_NEAR(barrier, 2 / s.tau_v_s * (b + p.dot(dvi - dvj)), 1e-9 * (1 + std::abs(barrier))) << trial;
  }
}

TEST(SafetyFilter, TheSharesSumToOneAndTheLeaderYieldsLeast) {
  SafetySpec s;
  EXPECT_EQ(PairShare(s, 0, 3, 0) + PairShare(s, 3, 0, 0), 1.0);
  EXPECT_EQ(PairShare(s, 0, 3, 0), 0.1);
  EXPECT_EQ(PairShare(s, 1, 2, 0), 0.5);
}

// Two UAVs flying at each other (closing at 10 m/s), tracking their commands
// with the lag the filter assumes; the method keeps asking for the collision.
double ClosestApproach(bool filtered, int leader) {
  SafetySpec s;
  s.enabled = true;
  const Eigen::Vector3d V(30, 0, 0);
  std::vector<Eigen::Vector3d> p = {{0, 0, 500}, {60, 0.5, 500}}, v = {V + Eigen::Vector3d(5, 0, 0), V - Eigen::Vector3d(5, 0, 0)};
  const std::vector<Eigen::Vector3d> wind(2, Eigen::Vector3d::Zero());
  const std::vector<Eigen::Vector3d> method = {{3, 0, 0}, {-3, 0, 0}};
  const double dt = 0.02;
  double closest = 1e9;
  for (int k = 0; k < 1500; ++k) {
    std::vector<Eigen::Vector3d> cmd = method;
    if (filtered) {
      const SafetyOutput out = FilterCommands(s, {p, v, wind, method, leader, V, 3.0, 10.0});
      cmd = out.commands_mps;
    }
    for (int i = 0; i < 2; ++i) {  // the lag model, exactly over a held command
      const double a = std::exp(-dt / s.tau_v_s);
      const Eigen::Vector3d target = V + cmd[i];
      p[i] += target * dt + (v[i] - target) * s.tau_v_s * (1 - a);
      v[i] = target + (v[i] - target) * a;
    }
    closest = std::min(closest, (p[0] - p[1]).norm());
  }
  return closest;
}

TEST(SafetyFilter, AHeadOnPairStaysApartOnlyWithTheFilter) {
  EXPECT_LT(ClosestApproach(false, 0), 1.0);
  EXPECT_GE(ClosestApproach(true, 0), 7.0 - 0.05);
  EXPECT_GE(ClosestApproach(true, 1), 7.0 - 0.05);
}

TEST(SafetyFilter, InsideTheBarrierTheFollowerOpensNineTimesAsMuchAsTheLeader) {
  // 6.5 m apart (D = 7 m), flying alike, the method asking for nothing: the
  // least changes that restore the barrier are along p, in the ratio of
  // the shares, 0.9 : 0.1 (1.87 and 0.21 m/s, inside the 3 m/s box).
  SafetySpec s;
  s.enabled = true;
  const Eigen::Vector3d V(30, 0, 0);
  const std::vector<Eigen::Vector3d> p = {{0, 0, 500}, {3.9, 5.2, 500}}, v = {V, V}, w(2, Eigen::Vector3d::Zero()),
                                     dv(2, Eigen::Vector3d::Zero());
  const SafetyOutput out = FilterCommands(s, {p, v, w, dv, 0, V, 3.0, 10.0});
  const double leader = out.commands_mps[0].norm(), follower = out.commands_mps[1].norm();
  EXPECT_GT(leader, 0);
  EXPECT_NEAR(follower / leader, 9.0, 1e-9);
  // Each moves away from the other.
  EXPECT_LT(out.commands_mps[0].dot(p[1] - p[0]), 0);
  EXPECT_GT(out.commands_mps[1].dot(p[1] - p[0]), 0);
}

TEST(SafetyFilter, ASafeCommandIsLeftAsItIs) {
  SafetySpec s;
  s.enabled = true;
  const Eigen::Vector3d V(30, 0, 0);
  const std::vector<Eigen::Vector3d> p = {{0, 0, 500}, {0, 40, 500}}, v = {V, V}, w(2, Eigen::Vector3d::Zero()),
                                     dv = {{1, -2, 0.5}, {-1, 2, 0}};
  const SafetyOutput out = FilterCommands(s, {p, v, w, dv, 0, V, 3.0, 10.0});
  EXPECT_EQ(out.commands_mps, dv);
  EXPECT_EQ(out.active, (std::vector<char>{0, 0}));
}

TEST(SafetyFilter, WhenNothingCanHoldTheViolationIsLeastAndCounted) {
  // Three UAVs 2 m apart in a line, closing fast, with D = 7 m and a 0.5 m/s
  // box: no command in the box satisfies the middle one's two constraints.
  SafetySpec s;
  s.enabled = true;
  const Eigen::Vector3d V(30, 0, 0);
  const std::vector<Eigen::Vector3d> p = {{0, 0, 500}, {2, 0, 500}, {4, 0, 500}};
  const std::vector<Eigen::Vector3d> v = {V + Eigen::Vector3d(3, 0, 0), V, V - Eigen::Vector3d(3, 0, 0)};
  const std::vector<Eigen::Vector3d> w(3, Eigen::Vector3d::Zero()), dv(3, Eigen::Vector3d::Zero());
  const SafetyOutput out = FilterCommands(s, {p, v, w, dv, 0, V, 0.5, 10.0});
  EXPECT_EQ(out.infeasible[1], 1);
  EXPECT_LE(out.commands_mps[1].cwiseAbs().maxCoeff(), 0.5 + 1e-9);  // the box holds
}

TEST(SafetyFilter, TheClosestSlotsAreNamed) {
  const SlotSpacing a = ClosestSlots({{30, 0, 0}, {20, 20, 0}, {-20, -20, 0}, {25, 16, 0}});
  EXPECT_EQ(a.a, 1);
  EXPECT_EQ(a.b, 3);
  EXPECT_NEAR(a.distance_m, std::hypot(5.0, 4.0), 1e-12);
  const SlotSpacing b = ClosestSlots({{3, 0, 0}, {40, 0, 0}});
  EXPECT_EQ(b.a, -1);  // the leader's place
  EXPECT_EQ(b.b, 0);
}

}  // namespace
}  // namespace uavform
