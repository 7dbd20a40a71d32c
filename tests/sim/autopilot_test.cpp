#include "sim/autopilot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/units.hpp"

namespace uavform {
namespace {

TEST(Autopilot, DesiredFlightPathUsesAtan2InEveryQuadrant) {
  const Eigen::Vector3d cruise(30.0, 0.0, 0.0);
  const FlightPathTarget t = DesiredFlightPath(cruise, Eigen::Vector3d(-60.0, -30.0, 0.0));  // (-30, -30, 0)
  EXPECT_NEAR(t.V_mps, 30.0 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(t.psi_rad, -3.0 * kPi / 4.0, 1e-12);
  const FlightPathTarget climb = DesiredFlightPath(cruise, Eigen::Vector3d(0.0, 0.0, 30.0));
  EXPECT_NEAR(climb.gamma_rad, kPi / 4.0, 1e-12);
}

TEST(Autopilot, HeadingErrorIsWrappedAndBankTurnsTowardTheTarget) {
  const UavInput trim{69.0, 0.09, 0.0};
  const AutopilotGains g;
  const InputLimits lim;
  const UavStateRate still{};
  // Flying at psi = 179 deg, target psi = -179 deg: the short way is +2 deg
  // (toward +y), which needs positive bank.
  const UavState s{0, 0, 500, 30.0, 0.0, DegToRad(179.0)};
  FlightPathTarget t{30.0, 0.0, DegToRad(-179.0)};
  const AutopilotOutput out = AutopilotCommand(s, still, t, 30.0, trim, g, lim);
  EXPECT_NEAR(out.command.sigma_rad, -g.kp[2] * DegToRad(-2.0), 1e-12);
  EXPECT_GT(out.command.sigma_rad, 0.0);
  EXPECT_FALSE(out.saturated);
}

TEST(Autopilot, TrimIsReturnedAtZeroErrorAndLimitsClip) {
  const UavInput trim{69.0, 0.09, 0.0};
  const AutopilotGains g;
  const InputLimits lim;
  const UavState s{0, 0, 500, 30.0, 0.0, 0.0};
  const AutopilotOutput at_trim = AutopilotCommand(s, {}, {30.0, 0.0, 0.0}, 30.0, trim, g, lim);
  EXPECT_EQ(at_trim.command.thrust_N, 69.0);
  EXPECT_EQ(at_trim.command.alpha_rad, 0.09);
  EXPECT_EQ(at_trim.command.sigma_rad, 0.0);
  // 10 m/s too slow: T = 69 + 3000 * 10/30 = 1069 N, clipped to 400 N.
  const AutopilotOutput slow = AutopilotCommand(s, {}, {40.0, 0.0, 0.0}, 30.0, trim, g, lim);
  EXPECT_EQ(slow.command.thrust_N, lim.thrust_max_N);
  EXPECT_TRUE(slow.saturated);
}

TEST(Autopilot, DerivativeTermOpposesTheRate) {
  const UavInput trim{69.0, 0.09, 0.0};
  const AutopilotGains g;
  UavStateRate rate{};
  rate.dgamma_radps = 0.1;  // climbing faster and faster: less alpha
  const AutopilotOutput out =
      AutopilotCommand({0, 0, 500, 30.0, 0.0, 0.0}, rate, {30.0, 0.0, 0.0}, 30.0, trim, g, InputLimits{});
  EXPECT_NEAR(out.command.alpha_rad, 0.09 - g.kd[1] * 0.1, 1e-15);
}

TEST(Limiter, KindsBehaveAsDocumented) {
  const Eigen::Vector3d dv(10.0, -1.0, 0.0);
  EXPECT_EQ(LimitVelocityCommand(dv, {LimiterKind::kNone, 3.0}), dv);
  EXPECT_EQ(LimitVelocityCommand(dv, {LimiterKind::kClamp, 3.0}), Eigen::Vector3d(3.0, -1.0, 0.0));
  const Eigen::Vector3d t = LimitVelocityCommand(dv, {LimiterKind::kTanh, 3.0});
  EXPECT_NEAR(t.x(), 3.0 * std::tanh(10.0 / 3.0), 1e-15);
  EXPECT_NEAR(t.y(), -3.0 * std::tanh(1.0 / 3.0), 1e-15);
  EXPECT_EQ(t.z(), 0.0);
}

}  // namespace
}  // namespace uavform
