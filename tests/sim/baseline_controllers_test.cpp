// sim/baseline_controllers.hpp: with the tracking ideal (dp/dt = V + dV, a
// leader at constant velocity), each law's slot error decays at the rate its
// linear analysis predicts: e^-kt for pd_slot; for consensus the modes of
// L + B, e^-kt for the mode where every follower's error is the same and
// e^-(N+1)kt for the others (N followers, all-to-all, each seeing the
// leader). Integrated here with small explicit Euler steps, independent of
// the closed loop.

#include "sim/baseline_controllers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace uavform {
namespace {

constexpr double kDt = 1e-4;  // Euler's error in the rate: O(k dt), far below the tolerance

struct Flight {
  std::vector<Eigen::Vector3d> p;   // 0 is the leader
  std::vector<Eigen::Vector3d> d;   // followers' slot offsets
};

// Flies t seconds with ideal tracking; returns the slot errors p0 + d_i - p_i.
std::vector<Eigen::Vector3d> Fly(const ControllerSpec& spec, Flight f, double t) {
  const Eigen::Vector3d V(30, 0, 0);
  const int n = static_cast<int>(f.p.size());
  std::vector<int> followers;
  for (int i = 1; i < n; ++i) followers.push_back(i);
  std::vector<Eigen::Vector3d> v(n, V);
  for (int k = 0; k < static_cast<int>(std::lround(t / kDt)); ++k) {
    const std::vector<Eigen::Vector3d> dv = BaselineCommands(spec, {f.p, v, 0, followers, f.d, V});
    EXPECT_EQ(dv[0], Eigen::Vector3d::Zero());  // the leader flies its cruise
    for (int i = 0; i < n; ++i) {
      v[i] = V + dv[i];
      f.p[i] += kDt * v[i];
    }
  }
  std::vector<Eigen::Vector3d> e;
  for (int i = 1; i < n; ++i) e.push_back(f.p[0] + f.d[i - 1] - f.p[i]);
  return e;
}

Flight Start(const std::vector<Eigen::Vector3d>& errors) {
  Flight f;
  f.p.push_back({0, 0, 500});
  for (size_t i = 0; i < errors.size(); ++i) {
    f.d.push_back({-20.0 * (i + 1), 15.0 * (i % 2 ? 1 : -1), 0});
    f.p.push_back(f.p[0] + f.d.back() - errors[i]);
  }
  return f;
}

TEST(BaselineControllers, PdSlotErrorsDecayAsExpMinusKt) {
  const ControllerSpec spec{ControllerKind::kPdSlot, 0.3};
  const std::vector<Eigen::Vector3d> e0 = {{10, -4, 2}, {-6, 8, -1}, {3, 3, 5}};
  const double t = 4.0;
  const std::vector<Eigen::Vector3d> e = Fly(spec, Start(e0), t);
  for (size_t i = 0; i < e0.size(); ++i) EXPECT_LT((e[i] - e0[i] * std::exp(-0.3 * t)).norm(), 1e-3 * e0[i].norm()) << i;
}

TEST(BaselineControllers, ConsensusModesDecayAtTheEigenvaluesOfLPlusB) {
  const double k = 0.2, t = 3.0;
  const ControllerSpec spec{ControllerKind::kConsensus, k};
  // The common mode (every error the same): eigenvalue 1.
  const Eigen::Vector3d c(5, -3, 2);
  const std::vector<Eigen::Vector3d> common = Fly(spec, Start({c, c, c, c}), t);
  for (const auto& e : common) EXPECT_LT((e - c * std::exp(-k * t)).norm(), 1e-3 * c.norm());
  // A difference mode (errors summing to zero): eigenvalue N + 1 = 5.
  const Eigen::Vector3d a(4, 1, -2);
  const std::vector<Eigen::Vector3d> diff0 = {a, -a, 2 * a, -2 * a};
  const std::vector<Eigen::Vector3d> diff = Fly(spec, Start(diff0), t);
  for (size_t i = 0; i < diff0.size(); ++i) {
    EXPECT_LT((diff[i] - diff0[i] * std::exp(-5 * k * t)).norm(), 1e-3 * diff0[i].norm()) << i;
  }
}

}  // namespace
}  // namespace uavform
