#include "sim/airframe.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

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

TEST(Airframe, TrimAlongAnInclinedPathIsAnEquilibriumOfThatPath) {
  const Airframe a;
  const Environment env{IsaDensity_kgpm3(500), 9.80665};
  const double V = 30.6;
  const Trim level = SolveTrim(V, a, env);
  for (double gamma_deg : {-3.0, -1.0, 2.0, 5.0}) {
    const double gamma = DegToRad(gamma_deg);
    const Trim t = SolveTrim(V, a, env, gamma);
    const UavStateRate r = Dynamics({0, 0, 500, V, gamma, 0}, {t.thrust_N, t.alpha_rad, 0.0}, a, env);
    EXPECT_NEAR(r.dV_mps2, 0.0, 1e-9) << gamma_deg;
    EXPECT_NEAR(r.dgamma_radps, 0.0, 1e-9) << gamma_deg;
    // Near the level alpha, T cos(alpha) = D + m g sin(gamma): the thrust moves by about m g sin(gamma).
    EXPECT_NEAR(t.thrust_N - level.thrust_N, a.mass_kg * env.gravity_mps2 * std::sin(gamma), 0.02 * level.thrust_N) << gamma_deg;
  }
}

TEST(Airframe, ADescentSteeperThanTheGlideHasNoTrim) {
  const Airframe a;
  const Environment env{IsaDensity_kgpm3(500), 9.80665};
  const Trim level = SolveTrim(30.6, a, env);
  // The glide angle at this airspeed: sin(gamma_glide) = -D / (m g) at about the level alpha.
  const double glide = std::asin(-level.thrust_N * std::cos(level.alpha_rad) / (a.mass_kg * env.gravity_mps2));
  EXPECT_NO_THROW(SolveTrim(30.6, a, env, 0.9 * glide));
  try {
    SolveTrim(30.6, a, env, 1.2 * glide);
    FAIL() << "a descent at 1.2 times the glide angle trimmed";
  } catch (const TrimError& e) {
    EXPECT_NE(e.reason().find("needs a thrust of -"), std::string::npos) << e.reason();
    EXPECT_NE(e.reason().find("gamma = "), std::string::npos) << e.reason();
  }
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

// The trim search stays in the model's alpha range [-30, 30] deg and says
// why there is no trim there: with mass_kg = 5000 an unbounded Newton search
// would wander to alpha + 2 pi = 360.9 deg and report that as the trim.
TEST(Airframe, TrimStaysWithinThirtyDegrees) {
  Airframe a;
  a.mass_kg = 5000.0;
  const Environment env{1.1673, kStandardGravity_mps2};
  // Independently: the most the wing can do in range is at alpha = 30 deg, where
  // lift plus the vertical part of T = D / cos(alpha) carry (L + D tan 30)/(m g).
  const double qS = 0.5 * 1.1673 * 30.45 * 30.45 * 2.508;
  const double cl = 0.1211 + 5.397 * DegToRad(30.0);
  const double lift = qS * cl, drag = qS * (0.0102 + 0.1073 * cl * cl);
  const double share = (lift + drag * std::tan(DegToRad(30.0))) / (5000.0 * kStandardGravity_mps2);
  EXPECT_NEAR(share, 0.09663, 5e-6);  // by hand: L = 3999.7 N, D = 1278.6 N, 4737.9 N of 49033 N
  try {
    SolveTrim(30.45, a, env);
    FAIL() << "expected no trim";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "SolveTrim(): no level trim at V = 30.45 m/s with alpha in [-30, 30] deg: lift and the thrust's "
              "vertical part carry at most 0.09663 times the weight (49033 N), at alpha = 30 deg");
  }
}

// Too much lift everywhere in range is no trim either: with cl0 = 16 the
// only root is a "trim" at alpha = -163 deg and T = -69.9 N.
TEST(Airframe, TooMuchLiftEverywhereInRangeIsNoTrim) {
  Airframe a;
  a.cl0 = 16.0;
  const Environment env{1.1673, kStandardGravity_mps2};
  try {
    const Trim t = SolveTrim(30.45, a, env);
    FAIL() << "expected no trim, got alpha = " << RadToDeg(t.alpha_rad) << " deg";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("SolveTrim(): no level trim at V = 30.45 m/s with alpha in [-30, 30] deg: "
                                          "lift and the thrust's vertical part carry at least ", 0), 0u) << e.what();
  }
}

// Non-finite or overflowing input is a clear error that names the
// parameter; no NaN reaches the message.
TEST(Airframe, TrimOfNonFiniteOrOverflowingInputIsAClearError) {
  const Environment env{1.1673, kStandardGravity_mps2};
  auto message = [&](double V, const Airframe& a, const Environment& e) -> std::string {
    try {
      SolveTrim(V, a, e);
    } catch (const std::invalid_argument& ex) {
      return ex.what();
    }
    return "(no std::invalid_argument)";
  };
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message(inf, Airframe{}, env), "SolveTrim(): V_mps must be finite and positive, got inf");
  EXPECT_EQ(message(nan, Airframe{}, env), "SolveTrim(): V_mps must be finite and positive, got nan");
  Airframe a;
  a.mass_kg = nan;
  EXPECT_EQ(message(30.45, a, env), "SolveTrim(): mass_kg must be finite and positive, got nan");
  a = Airframe{};
  a.cd0 = -1.0;
  EXPECT_EQ(message(30.45, a, env), "SolveTrim(): cd0 must be finite and not negative, got -1");
  a = Airframe{};
  a.cl0 = inf;
  EXPECT_EQ(message(30.45, a, env), "SolveTrim(): cl0 must be finite, got inf");
  EXPECT_EQ(message(30.45, Airframe{}, Environment{inf, 9.8}), "SolveTrim(): density_kgpm3 must be finite and positive, got inf");
  // Finite but overflowing: C_D0 = 1e308 makes the drag infinite.
  a = Airframe{};
  a.cd0 = 1e308;
  EXPECT_EQ(message(30.45, a, env),
            "SolveTrim(): the aerodynamic forces at V = 30.45 m/s overflow (lift or drag is not finite at alpha = -30 deg)");
}

TEST(Airframe, TrimErrorCarriesTheBareReason) {
  Airframe a;
  a.mass_kg = 5000.0;
  try {
    SolveTrim(30.45, a, {1.1673, kStandardGravity_mps2});
    FAIL() << "expected no trim";
  } catch (const TrimError& e) {
    EXPECT_EQ("SolveTrim(): " + e.reason(), std::string(e.what()));
    EXPECT_EQ(e.reason().rfind("no level trim at V = 30.45 m/s", 0), 0u) << e.reason();
  }
}

// The trim sits on the root of h nearest alpha = 0 and stays in range for
// airframes across the scene ranges; it is an equilibrium of (4)-(5).
TEST(Airframe, TrimIsAnEquilibriumAcrossTheRanges) {
  for (double mass : {1.0, 85.68, 300.0}) {
    for (double V : {15.0, 30.45, 80.0}) {
      Airframe a;
      a.mass_kg = mass;
      const Environment env{IsaDensity_kgpm3(500.0), kStandardGravity_mps2};
      Trim t;
      try {
        t = SolveTrim(V, a, env);
      } catch (const TrimError&) {
        continue;  // e.g. 300 kg at 15 m/s: too heavy for the wing
      }
      EXPECT_LE(std::abs(t.alpha_rad), kTrimAlphaMax_rad);
      EXPECT_GE(t.thrust_N, 0.0);
      const UavStateRate r = Dynamics({0, 0, 500, V, 0, 0}, {t.thrust_N, t.alpha_rad, 0.0}, a, env);
      EXPECT_LT(std::abs(r.dV_mps2), kTrimResidual) << mass << " kg at " << V << " m/s";
      EXPECT_LT(std::abs(V * r.dgamma_radps), kTrimResidual) << mass << " kg at " << V << " m/s";
    }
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
