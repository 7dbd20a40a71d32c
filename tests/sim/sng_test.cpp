#include "sim/sng.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <random>

#include "test_util.hpp"

namespace uavform {
namespace {

constexpr double kStationarityTol = 1e-8;  // relative to the gradient's scale
constexpr double kRoundoff = 1e-9;         // relative slack on the varsigma_1 bound

// Independent statement of the game on one axis a: utilities (17)-(18) and
// the Hamiltonian H_i = r_i + chi_i f, written out from the paper's formulas.
struct AxisData {
  double w, b0;
  std::vector<double> b;
  double q0, r0, qf, rf, c, d;
};

AxisData Axis(const FormationDeviation& f, const GameWeights& g, int a) {
  AxisData x{f.w_m2[a], f.b_leader_m[a], {}, g.q_leader[a], g.r_leader[a], g.q_follower[a], g.r_follower[a], g.c[a], g.d[a]};
  for (const auto& bj : f.b_follower_m) x.b.push_back(bj[a]);
  return x;
}

double Rate(const AxisData& x, double dv0, const std::vector<double>& dv) {
  double f = x.b0 * dv0;
  for (size_t j = 0; j < dv.size(); ++j) f += x.b[j] * dv[j];
  return f;
}
double R0(const AxisData& x, double dv0, const std::vector<double>& dv) {
  double u = dv0;
  for (double v : dv) u += x.c * v;
  return 0.5 * x.q0 * x.w * x.w + x.r0 * u * u;
}
double Rj(const AxisData& x, double dv0, double dvj) {
  const double v = dvj + x.d * dv0;
  return 0.5 * x.qf * x.w * x.w + x.rf * v * v;
}

FormationDeviation RandomFormation(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-20, 20);
  std::vector<Eigen::Vector3d> f(n), d(n);
  for (int i = 0; i < n; ++i) {
    f[i] = {u(rng), u(rng), u(rng)};
    d[i] = {u(rng), u(rng), u(rng)};
  }
  return ComputeFormationDeviation(Eigen::Vector3d(u(rng), u(rng), u(rng)), f, d);
}

GameWeights RandomWeights(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> pos(0.2, 3.0), cd(0.0, 0.6);
  GameWeights g;
  for (int a = 0; a < 3; ++a) {
    g.q_leader[a] = pos(rng);
    g.r_leader[a] = pos(rng);
    g.q_follower[a] = pos(rng);
    g.r_follower[a] = pos(rng);
    g.c[a] = cd(rng) / n;
    g.d[a] = cd(rng);
  }
  return g;
}

TEST(Sng, PoliciesAreStationaryPointsOfTheHamiltonians) {
  std::mt19937 rng(439);
  std::uniform_real_distribution<double> chi_dist(-5, 5);
  for (int rep = 0; rep < 50; ++rep) {
    const int n = 1 + rep % 7;
    const FormationDeviation f = RandomFormation(rng, n);
    const GameWeights g = RandomWeights(rng, n);
    Eigen::Vector3d chi0(chi_dist(rng), chi_dist(rng), chi_dist(rng));
    std::vector<Eigen::Vector3d> chif(n);
    for (auto& c : chif) c = {chi_dist(rng), chi_dist(rng), chi_dist(rng)};
    const SngPolicy p = EvaluatePolicies(f, g, chi0, chif);
    for (int a = 0; a < 3; ++a) {
      const AxisData x = Axis(f, g, a);
      std::vector<double> dv(n);
      for (int j = 0; j < n; ++j) dv[j] = p.dv_follower_mps[j][a];
      const double dv0 = p.dv_leader_mps[a];
      // H is quadratic in each dV, so a central difference is exact for any
      // step; a unit step keeps roundoff (from the w^2 term) small.
      const double h = 1.0;
      for (int j = 0; j < n; ++j) {
        auto Hj = [&](double dvj) {
          std::vector<double> v = dv;
          v[j] = dvj;
          return Rj(x, dv0, dvj) + chif[j][a] * Rate(x, dv0, v);
        };
        const double grad = (Hj(dv[j] + h) - Hj(dv[j] - h)) / (2 * h);
        const double scale = std::abs(chif[j][a] * x.b[j]) + std::abs(x.rf * dv[j]) + 1.0;
        EXPECT_NEAR(grad / scale, 0.0, kStationarityTol) << "follower " << j << " axis " << a;
      }
      // Leader: followers respond with dV_j(dV_0) = -D dV_0 - 1/2 R_j^-1 b_j chi_j.
      auto H0 = [&](double v0) {
        std::vector<double> v(n);
        for (int j = 0; j < n; ++j) v[j] = -x.d * v0 - 0.5 * x.b[j] * chif[j][a] / x.rf;
        return R0(x, v0, v) + chi0[a] * Rate(x, v0, v);
      };
      const double grad0 = (H0(dv0 + h) - H0(dv0 - h)) / (2 * h);
      const double scale0 = std::abs(chi0[a] * x.b0) + std::abs(x.r0 * dv0) + 1.0;
      EXPECT_NEAR(grad0 / scale0, 0.0, kStationarityTol) << "leader axis " << a;
    }
  }
}

TEST(Sng, FixedPointSatisfiesTheHjbEquationsToTolerance) {
  std::mt19937 rng(2025);
  SngSettings s;
  s.max_iterations = 500;
  for (int rep = 0; rep < 40; ++rep) {
    const int n = 1 + rep % 6;
    const FormationDeviation f = RandomFormation(rng, n);
    const GameWeights g = RandomWeights(rng, n);
    const SngResult r = SolveSng(f, g, s);
    ASSERT_TRUE(r.converged) << "rep " << rep;
    const Utilities u = EvaluateUtilities(f, g, r.policy);
    for (int a = 0; a < 3; ++a) {
      if (r.axis_status[a] != AxisStatus::kIterated) continue;
      const AxisData x = Axis(f, g, a);
      std::vector<double> dv(n);
      for (int j = 0; j < n; ++j) dv[j] = r.policy.dv_follower_mps[j][a];
      const double rate = Rate(x, r.policy.dv_leader_mps[a], dv);
      const double bound = s.tolerance * std::abs(rate) * (1 + kRoundoff) + 1e-12;
      EXPECT_LE(std::abs(u.leader[a] + r.chi_leader[a] * rate), bound);
      for (int j = 0; j < n; ++j) EXPECT_LE(std::abs(u.follower[j][a] + r.chi_follower[j][a] * rate), bound);
      EXPECT_LE(r.hjb_residual_max[a], bound);
      EXPECT_LT(rate, 0.0) << "the equilibrium must decrease w on axis " << a;
    }
  }
}

TEST(Sng, OneFollowerSymmetricGameMatchesHandSolution) {
  // Leader at 0, one follower with e = 4 on every axis, C = D = 0, q = r = 1.
  // By symmetry chi_0 = chi_1 = chi; f = -e^2 chi / r and r_i = q w^2 / 2 +
  // e^2 chi^2 / (4 r), so r_i + chi f = 0 gives chi = |e| sqrt(2 q r / 3) / 2
  // and dV_0 = -e chi / (2 r) = -e|e| sqrt(2 q / (3 r)) / 4 = -4 sqrt(2/3).
  const FormationDeviation f = ComputeFormationDeviation(Eigen::Vector3d::Zero(), {Eigen::Vector3d(-4, -4, -4)},
                                                 {Eigen::Vector3d::Zero()});
  GameWeights g;
  g.c.setZero();
  g.d.setZero();
  SngSettings s;
  s.tolerance = 1e-12;
  const SngResult r = SolveSng(f, g, s);
  ASSERT_TRUE(r.converged);
  const double chi = 2.0 * std::sqrt(2.0 / 3.0);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(r.chi_leader[a], chi, 1e-9);
    EXPECT_NEAR(r.chi_follower[0][a], chi, 1e-9);
    EXPECT_NEAR(r.policy.dv_leader_mps[a], -4.0 * std::sqrt(2.0 / 3.0), 1e-9);
    EXPECT_NEAR(r.policy.dv_follower_mps[0][a], 4.0 * std::sqrt(2.0 / 3.0), 1e-9);
  }
}

TEST(Sng, PaperInitialStateConvergesAndDecreasesEveryAxis) {
  const auto p = test::PaperPositions();
  const auto d = test::PaperSlots();
  const FormationDeviation f = ComputeFormationDeviation(p[3], {p[0], p[1], p[2], p[4], p[5], p[6]},
                                                 {d[1], d[0], d[5], d[3], d[4], d[2]});
  const SngResult r = SolveSng(f, GameWeights{}, SngSettings{});
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, 100);
  for (int a = 0; a < 3; ++a) EXPECT_LT(r.dw_dt_m2ps[a], 0.0);
  // paper-notes section 4: with Q = R = I the commands reach about 1.1 km/s.
  double max_dv = r.policy.dv_leader_mps.cwiseAbs().maxCoeff();
  for (const auto& v : r.policy.dv_follower_mps) max_dv = std::max(max_dv, v.cwiseAbs().maxCoeff());
  EXPECT_GT(max_dv, 500.0);
  EXPECT_LT(max_dv, 2000.0);
}

TEST(Sng, AxisAtRestGivesZeroCommands) {
  // Followers exactly in their slots on z only.
  const FormationDeviation f = ComputeFormationDeviation(Eigen::Vector3d(0, 0, 100), {Eigen::Vector3d(-5, 3, 100)},
                                                 {Eigen::Vector3d(0, 0, 0)});
  const SngResult r = SolveSng(f, GameWeights{}, SngSettings{});
  EXPECT_EQ(r.axis_status[2], AxisStatus::kAtRest);
  EXPECT_EQ(r.policy.dv_leader_mps.z(), 0.0);
  EXPECT_EQ(r.policy.dv_follower_mps[0].z(), 0.0);
  EXPECT_TRUE(r.converged);
}

TEST(Sng, NeverReturnsNonFiniteValues) {
  // Random states from the formation to 1e-9 m away from it, and huge ones.
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> logscale(-9, 4), u(-1, 1);
  for (int rep = 0; rep < 2000; ++rep) {
    const int n = 1 + rep % 8;
    std::vector<Eigen::Vector3d> fp(n), d(n, Eigen::Vector3d::Zero());
    for (auto& v : fp) {
      for (int a = 0; a < 3; ++a) v[a] = (rep % 5 == 0 && a == rep % 3) ? 0.0 : u(rng) * std::pow(10.0, logscale(rng));
    }
    const FormationDeviation f = ComputeFormationDeviation(Eigen::Vector3d::Zero(), fp, d);
    const SngResult r = SolveSng(f, GameWeights{}, SngSettings{});
    ASSERT_TRUE(r.policy.dv_leader_mps.allFinite()) << rep;
    for (const auto& v : r.policy.dv_follower_mps) ASSERT_TRUE(v.allFinite()) << rep;
    ASSERT_TRUE(r.chi_leader.allFinite());
    ASSERT_TRUE(std::isfinite(r.final_delta_chi));
  }
}

std::string SngError(const FormationDeviation& f, const GameWeights& g, const SngSettings& s) {
  try {
    SolveSng(f, g, s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no std::invalid_argument)";
}

// Non-finite input and bad settings are a clear error naming the value.
// Checked first, because w > 0 is false for NaN: Algorithm 1 would take a NaN
// axis for one at rest and report the call converged with zero commands.
TEST(Sng, NonFiniteInputAndBadSettingsAreAClearError) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const FormationDeviation good = ComputeFormationDeviation(Eigen::Vector3d::Zero(), {Eigen::Vector3d(-4, -4, -4)},
                                                    {Eigen::Vector3d::Zero()});
  FormationDeviation f = good;
  f.w_m2.x() = nan;
  EXPECT_EQ(SngError(f, GameWeights{}, SngSettings{}), "SolveSng(): w_m2 must be finite, got [nan, 8, 8]");
  f = good;
  f.b_leader_m.z() = inf;
  EXPECT_EQ(SngError(f, GameWeights{}, SngSettings{}), "SolveSng(): b_leader_m must be finite, got [4, 4, inf]");
  f = good;
  f.b_follower_m[0].y() = -inf;
  EXPECT_EQ(SngError(f, GameWeights{}, SngSettings{}), "SolveSng(): b_follower_m[0] must be finite, got [-4, -inf, -4]");
  GameWeights g;
  g.r_follower.y() = 0.0;
  EXPECT_EQ(SngError(good, g, SngSettings{}), "SolveSng(): r_follower must be finite and positive, got [1, 0, 1]");
  g = GameWeights{};
  g.d.x() = nan;
  EXPECT_EQ(SngError(good, g, SngSettings{}), "SolveSng(): d must be finite and not negative, got [nan, 0.4, 0.4]");
  g = GameWeights{};
  g.c.x() = 3.0;  // K = 1 - 1 * 3 * 0.4 = -0.2
  EXPECT_EQ(SngError(good, g, SngSettings{}),
            "SolveSng(): K = 1 - N c d must be positive on every axis (policy (29)), got [-0.2, 0.92, 0.92] with N = 1");
  SngSettings s;
  s.tolerance = nan;
  EXPECT_EQ(SngError(good, GameWeights{}, s), "SolveSng(): tolerance must be finite and positive, got nan");
  s = SngSettings{};
  s.chi0.z() = 0.0;
  EXPECT_EQ(SngError(good, GameWeights{}, s), "SolveSng(): chi0 must be finite with no zero component, got [1, 1, 0]");
  s = SngSettings{};
  s.max_iterations = 0;
  EXPECT_EQ(SngError(good, GameWeights{}, s), "SolveSng(): max_iterations must be at least 1, got 0");
}

// Finite input whose products overflow (with B = 1e200 the first policy's
// sum B dV is infinite) gives finite numbers: such an axis is diverged, with
// zero command, not degenerate and "converged" with an infinite or NaN dw/dt
// and HJB residual.
TEST(Sng, OverflowingInputGivesFiniteNumbers) {
  for (double scale : {1e100, 1e160, 1e200, 1e300}) {
    FormationDeviation f;
    f.w_m2 = Eigen::Vector3d::Constant(scale);
    f.b_leader_m = Eigen::Vector3d::Constant(scale);
    f.b_follower_m = {Eigen::Vector3d::Constant(-scale), Eigen::Vector3d::Constant(-0.5 * scale)};
    const SngResult r = SolveSng(f, GameWeights{}, SngSettings{});
    ASSERT_TRUE(r.policy.dv_leader_mps.allFinite()) << scale;
    for (const auto& v : r.policy.dv_follower_mps) ASSERT_TRUE(v.allFinite()) << scale;
    ASSERT_TRUE(r.chi_leader.allFinite()) << scale;
    for (const auto& v : r.chi_follower) ASSERT_TRUE(v.allFinite()) << scale;
    ASSERT_TRUE(r.dw_dt_m2ps.allFinite()) << scale << ": " << r.dw_dt_m2ps.transpose();
    ASSERT_TRUE(r.hjb_residual_max.allFinite()) << scale << ": " << r.hjb_residual_max.transpose();
    ASSERT_TRUE(std::isfinite(r.final_delta_chi)) << scale;
    for (int a = 0; a < 3; ++a) {
      // Either a real solution (finite and decreasing w) or a diverged axis with no command.
      if (r.axis_status[a] == AxisStatus::kDiverged) {
        EXPECT_EQ(r.policy.dv_leader_mps[a], 0.0);
        EXPECT_FALSE(r.converged);
      } else {
        EXPECT_LT(r.dw_dt_m2ps[a], 0.0) << scale << " axis " << a << " " << ToString(r.axis_status[a]);
      }
    }
  }
}

}  // namespace
}  // namespace uavform
