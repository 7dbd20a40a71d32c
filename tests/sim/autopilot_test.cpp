#include "sim/autopilot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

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

// A channel whose PD value is not a number is held at the trim input,
// clipped to the limits: std::clamp passes NaN through, and the actuators
// would integrate a NaN command.
TEST(Autopilot, AnUndefinedChannelHoldsTheTrimInput) {
  const UavInput trim{69.0, 0.09, 0.0};
  const AutopilotGains g;
  const InputLimits lim;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const FlightPathTarget target{30.0, 0.0, 0.0};
  // NaN airspeed: the thrust channel is undefined, the others are not.
  UavStateRate climbing{};
  climbing.dgamma_radps = 0.1;
  const AutopilotOutput a = AutopilotCommand({0, 0, 500, nan, 0.0, 0.0}, climbing, target, 30.0, trim, g, lim);
  EXPECT_EQ(a.command.thrust_N, 69.0);
  EXPECT_NEAR(a.command.alpha_rad, 0.09 - g.kd[1] * 0.1, 1e-15);
  EXPECT_EQ(a.command.sigma_rad, 0.0);
  EXPECT_TRUE(a.saturated);
  // Infinitely fast: the law says minimum thrust, and that is what it gets.
  const AutopilotOutput fast = AutopilotCommand({0, 0, 500, inf, 0.0, 0.0}, {}, target, 30.0, trim, g, lim);
  EXPECT_EQ(fast.command.thrust_N, lim.thrust_min_N);
  // Opposite infinite terms (e = +inf, de/dt = -inf) leave the law undefined.
  UavStateRate braking{};
  braking.dV_mps2 = -inf;
  const AutopilotOutput both = AutopilotCommand({0, 0, 500, inf, 0.0, 0.0}, braking, target, 30.0, trim, g, lim);
  EXPECT_EQ(both.command.thrust_N, 69.0);
  // A NaN heading (wrap of inf) and a NaN target hold bank and alpha at trim.
  const AutopilotOutput lost = AutopilotCommand({0, 0, 500, 30.0, 0.0, inf}, {}, {30.0, nan, 0.0}, 30.0, trim, g, lim);
  EXPECT_EQ(lost.command.sigma_rad, 0.0);
  EXPECT_EQ(lost.command.alpha_rad, 0.09);
  // A trim outside the limits is clipped like any command.
  const AutopilotOutput clipped =
      AutopilotCommand({0, 0, 500, nan, 0.0, 0.0}, {}, target, 30.0, {500.0, 0.09, 0.0}, g, lim);
  EXPECT_EQ(clipped.command.thrust_N, lim.thrust_max_N);
}

// Parameters without which no command within the limits exists are a clear
// error; a zero or NaN cruise speed or gain only makes the error term
// undefined, which holds the trim like a NaN state.
TEST(Autopilot, BadParametersAreAClearError) {
  const UavInput trim{69.0, 0.09, 0.0};
  const UavState s{0, 0, 500, 30.0, 0.0, 0.0};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto message = [&](double cruise, const UavInput& t, const AutopilotGains& g, const InputLimits& l) -> std::string {
    try {
      AutopilotCommand(s, {}, {30.0, 0.0, 0.0}, cruise, t, g, l);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(no std::invalid_argument)";
  };
  EXPECT_EQ(message(30.0, {nan, 0.09, 0.0}, {}, {}), "AutopilotCommand(): the trim input must be finite, got [nan, 0.09, 0]");
  InputLimits l;
  l.thrust_min_N = 500.0;
  EXPECT_EQ(message(30.0, trim, {}, l), "AutopilotCommand(): thrust limits must be finite and ordered, got [500, 400] N");
  l = InputLimits{};
  l.alpha_max_rad = nan;
  EXPECT_EQ(message(30.0, trim, {}, l), "AutopilotCommand(): alpha limits must be finite and ordered, got [-0.174533, nan] rad");
  l = InputLimits{};
  l.sigma_max_rad = -0.1;
  EXPECT_EQ(message(30.0, trim, {}, l), "AutopilotCommand(): the bank limit must be finite and not negative, got -0.1 rad");
  // Defined results: the speed error is 0/0 or NaN, so thrust holds the trim.
  const InputLimits lim;
  for (double cruise : {0.0, nan}) {
    const AutopilotOutput out = AutopilotCommand(s, {}, {31.0, 0.0, 0.0}, cruise, trim, AutopilotGains{}, lim);
    EXPECT_EQ(out.command.thrust_N, 69.0) << cruise;
    EXPECT_TRUE(out.saturated);
  }
  AutopilotGains g;
  g.kp.z() = nan;
  const AutopilotOutput out = AutopilotCommand(s, {}, {30.0, 0.0, 0.1}, 30.0, trim, g, lim);
  EXPECT_EQ(out.command.sigma_rad, 0.0);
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
