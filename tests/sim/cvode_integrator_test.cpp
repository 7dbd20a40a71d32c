#include "sim/cvode_integrator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace uavform {
namespace {

// y' = A y with A = [[-1, 0], [0, -1000]]: exact solution exp(-t), exp(-1000 t).
void Linear(double, std::span<const double> y, std::span<double> yd) {
  yd[0] = -y[0];
  yd[1] = -1000.0 * y[1];
}

TEST(CvodeIntegrator, MatchesTheExactSolutionWithBothMethods) {
  for (CvodeMethod method : {CvodeMethod::kAdams, CvodeMethod::kBdf}) {
    CvodeOptions o;
    o.method = method;
    o.rtol = 1e-9;
    o.atol = 1e-12;
    o.half_bandwidth = 0;  // diagonal Jacobian
    std::vector<double> y{1.0, 1.0};
    CvodeIntegrator ig(2, Linear, o, 0.0, y);
    ig.AdvanceTo(0.5, y);
    EXPECT_NEAR(y[0], std::exp(-0.5), 1e-7);
    EXPECT_NEAR(y[1], 0.0, 1e-7);
    // A restart continues from the given state.
    y = {2.0, 0.0};
    ig.Reset(0.5, y);
    ig.AdvanceTo(1.0, y);
    EXPECT_NEAR(y[0], 2.0 * std::exp(-0.5), 1e-7);
  }
}

TEST(CvodeIntegrator, AnExceptionInTheRightHandSideSurfacesWithItsMessage) {
  auto rhs = [](double t, std::span<const double>, std::span<double> yd) {
    if (t > 0.25) throw std::runtime_error("model left its envelope");
    yd[0] = 1.0;
  };
  std::vector<double> y{0.0};
  CvodeIntegrator ig(1, rhs, CvodeOptions{}, 0.0, y);
  try {
    ig.AdvanceTo(1.0, y);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "model left its envelope");
  }
}

TEST(CvodeIntegrator, TooMuchWorkIsReportedWithCvodesFlagName) {
  CvodeOptions o;
  o.max_steps = 5;
  o.rtol = 1e-10;
  o.atol = 1e-14;
  auto osc = [](double, std::span<const double> y, std::span<double> yd) {
    yd[0] = y[1];
    yd[1] = -1e4 * y[0];
  };
  std::vector<double> y{1.0, 0.0};
  CvodeIntegrator ig(2, osc, o, 0.0, y);
  try {
    ig.AdvanceTo(10.0, y);
    FAIL();
  } catch (const IntegratorError& e) {
    EXPECT_NE(std::string(e.what()).find("CV_TOO_MUCH_WORK"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace uavform
