#include "sim/arkode_integrator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace uavform {
namespace {

constexpr double kSolutionTol = 1e-7;  // at rtol 1e-9

// y' = A y with A = [[-1, 0], [0, -20]]: exact solution exp(-t), exp(-20 t).
void Linear(double, std::span<const double> y, std::span<double> yd) {
  yd[0] = -y[0];
  yd[1] = -20.0 * y[1];
}

TEST(ArkodeIntegrator, MatchesTheExactSolutionWithBothTables) {
  for (ErkTable table : {ErkTable::kBogackiShampine32, ErkTable::kDormandPrince54}) {
    ArkodeOptions o;
    o.table = table;
    o.rtol = 1e-9;
    o.atol = 1e-12;
    o.max_steps = 100000;
    std::vector<double> y{1.0, 1.0};
    ArkodeIntegrator ig(2, Linear, o, 0.0, y);
    ig.AdvanceTo(0.5, y);
    EXPECT_NEAR(y[0], std::exp(-0.5), kSolutionTol);
    EXPECT_NEAR(y[1], std::exp(-10.0), kSolutionTol);
    // A restart continues from the given state, and the counters keep counting.
    const long steps = ig.num_steps(), rhs = ig.num_rhs_evals();
    EXPECT_GT(steps, 0);
    EXPECT_GT(rhs, steps);
    y = {2.0, 0.0};
    ig.Reset(0.5, y);
    ig.AdvanceTo(1.0, y);
    EXPECT_NEAR(y[0], 2.0 * std::exp(-0.5), kSolutionTol);
    EXPECT_GT(ig.num_steps(), steps);
    EXPECT_GT(ig.num_rhs_evals(), rhs);
  }
}

TEST(ArkodeIntegrator, StopsExactlyAtTheStopTime) {
  // y' = 1 from 0: y(t) = t, which any Runge-Kutta method integrates exactly,
  // so y at the stop time shows whether the integrator stepped past it.
  auto one = [](double, std::span<const double>, std::span<double> yd) { yd[0] = 1.0; };
  std::vector<double> y{0.0};
  ArkodeIntegrator ig(1, one, ArkodeOptions{}, 0.0, y);
  for (int k = 1; k <= 50; ++k) {
    const double t = 0.02 * k;
    ig.AdvanceTo(t, y);
    ASSERT_NEAR(y[0], t, 1e-12) << "k = " << k;
    ig.Reset(t, y);
  }
}

TEST(ArkodeIntegrator, AnExceptionInTheRightHandSideSurfacesWithItsMessage) {
  auto rhs = [](double t, std::span<const double>, std::span<double> yd) {
    if (t > 0.25) throw std::runtime_error("model left its envelope");
    yd[0] = 1.0;
  };
  std::vector<double> y{0.0};
  ArkodeIntegrator ig(1, rhs, ArkodeOptions{}, 0.0, y);
  try {
    ig.AdvanceTo(1.0, y);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "model left its envelope");
  }
}

TEST(ArkodeIntegrator, TooMuchWorkIsReportedWithArkodesFlagName) {
  ArkodeOptions o;
  o.max_steps = 5;
  o.rtol = 1e-10;
  o.atol = 1e-14;
  auto osc = [](double, std::span<const double> y, std::span<double> yd) {
    yd[0] = y[1];
    yd[1] = -1e4 * y[0];
  };
  std::vector<double> y{1.0, 0.0};
  ArkodeIntegrator ig(2, osc, o, 0.0, y);
  try {
    ig.AdvanceTo(10.0, y);
    FAIL();
  } catch (const IntegratorError& e) {
    EXPECT_NE(std::string(e.what()).find("ARK_TOO_MUCH_WORK"), std::string::npos) << e.what();
  }
}

TEST(ArkodeIntegrator, RejectsAMismatchedState) {
  std::vector<double> y{1.0, 1.0};
  EXPECT_THROW(ArkodeIntegrator(3, Linear, ArkodeOptions{}, 0.0, y), std::invalid_argument);
  ArkodeOptions o;
  const std::vector<double> atol{1e-6};
  o.abs_tol = atol;
  EXPECT_THROW(ArkodeIntegrator(2, Linear, o, 0.0, y), std::invalid_argument);
}

}  // namespace
}  // namespace uavform
