#include "sim/airframe.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/units.hpp"

namespace uavform {
namespace {

constexpr double kHandTol = 1e-12;      // relative, hand-evaluated formulas
constexpr double kTrimResidual = 1e-9;  // m/s^2 and m/s^2 (V dgamma/dt)

TEST(Airframe, IsaDensityMatchesTables) {
  // ISA tables: 1.2250 kg/m^3 at sea level, 1.1673 at 500 m, 1.1117 at 1000 m
  // (four digits; published tables differ in the last one).
  constexpr double kTableTol = 1e-4;
  EXPECT_NEAR(IsaDensity_kgpm3(0.0), 1.2250, kTableTol);
  EXPECT_NEAR(IsaDensity_kgpm3(500.0), 1.1673, kTableTol);
  EXPECT_NEAR(IsaDensity_kgpm3(1000.0), 1.1117, kTableTol);
  EXPECT_THROW(IsaDensity_kgpm3(20000.0), std::invalid_argument);
}

TEST(Airframe, DynamicsMatchesHandDerivative) {
  // A climbing, banked, accelerating state; every term evaluated by hand below.
  const Airframe a;
  const Environment env{1.1, 9.81};
  const UavState s{1.0, 2.0, 3.0, 28.0, 0.1, 0.7};
  const UavInput u{150.0, 0.08, 0.3};
  const UavStateRate r = Dynamics(s, u, a, env);

  const double qS = 0.5 * 1.1 * 28.0 * 28.0 * 2.508;                  // 1081.4496 N
  const double CL = 0.1211 + 5.397 * 0.08;                             // 0.55286
  const double CD = 0.0102 + 0.1073 * CL * CL;
  const double L = qS * CL, D = qS * CD;
  const double m = 85.68, g = 9.81;
  const double Fn = 150.0 * std::sin(0.08) + L;
  EXPECT_NEAR(r.dx_mps, 28.0 * std::cos(0.1) * std::cos(0.7), kHandTol * 30);
  EXPECT_NEAR(r.dy_mps, 28.0 * std::cos(0.1) * std::sin(0.7), kHandTol * 30);
  EXPECT_NEAR(r.dz_mps, 28.0 * std::sin(0.1), kHandTol * 30);
  EXPECT_NEAR(r.dV_mps2, (150.0 * std::cos(0.08) - D - m * g * std::sin(0.1)) / m, kHandTol * 10);
  EXPECT_NEAR(r.dgamma_radps, (Fn * std::cos(0.3) - m * g * std::cos(0.1)) / (m * 28.0), kHandTol);
  EXPECT_NEAR(r.dpsi_radps, Fn * std::sin(0.3) / (m * 28.0 * std::cos(0.1)), kHandTol);
  // Numbers worked out on paper for this state, to 4 digits.
  EXPECT_NEAR(qS, 1081.4496, 1e-4);
  EXPECT_NEAR(L, 597.8902, 1e-3);
}

TEST(Airframe, PositiveBankTurnsTowardPlusY) {
  const Airframe a;
  const Environment env{IsaDensity_kgpm3(500.0), kStandardGravity_mps2};
  const Trim t = SolveTrim(30.45, a, env);
  const UavStateRate r = Dynamics({0, 0, 500, 30.45, 0, 0}, {t.thrust_N, t.alpha_rad, DegToRad(10.0)}, a, env);
  EXPECT_GT(r.dpsi_radps, 0.0);
}

TEST(Airframe, TrimIsAnEquilibrium) {
  const Airframe a;
  const Environment env{IsaDensity_kgpm3(500.0), kStandardGravity_mps2};
  const Trim t = SolveTrim(30.45, a, env);
  const UavStateRate r = Dynamics({0, 0, 500, 30.45, 0, 0}, {t.thrust_N, t.alpha_rad, 0.0}, a, env);
  EXPECT_LT(std::abs(r.dV_mps2), kTrimResidual);
  EXPECT_LT(std::abs(30.45 * r.dgamma_radps), kTrimResidual);
  EXPECT_EQ(r.dpsi_radps, 0.0);
  // paper-notes section 5: alpha about 5.24 deg, T about 69.2 N at 1.1673 kg/m^3.
  EXPECT_NEAR(RadToDeg(t.alpha_rad), 5.24, 0.01);
  EXPECT_NEAR(t.thrust_N, 69.2, 0.2);
}

TEST(Airframe, TrimFailsClearlyWhenTheWingCannotCarryTheWeight) {
  Airframe a;
  a.mass_kg = 5000.0;
  const Environment env{1.1673, kStandardGravity_mps2};
  try {
    SolveTrim(30.45, a, env);
    FAIL() << "expected no trim";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("SolveTrim(): no level trim"), std::string::npos) << e.what();
  }
}

TEST(Units, WrapPiIsHalfOpen) {
  EXPECT_DOUBLE_EQ(WrapPi(kPi), kPi);
  EXPECT_DOUBLE_EQ(WrapPi(-kPi), kPi);
  EXPECT_NEAR(WrapPi(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(WrapPi(-7.0), -7.0 + 2 * kPi, 1e-15);
}

}  // namespace
}  // namespace uavform
