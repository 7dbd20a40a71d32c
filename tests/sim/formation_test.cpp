#include "sim/formation.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace uavform {
namespace {

TEST(Formation, PaperInitialDeviation) {
  // Paper, Section 5: w(0) = [323.02, 357.29, 1162.68] m^2 with its assignment.
  const auto p = test::PaperPositions();
  const auto d = test::PaperSlots();
  const std::vector<Eigen::Vector3d> followers{p[0], p[1], p[2], p[4], p[5], p[6]};
  const std::vector<Eigen::Vector3d> offsets{d[1], d[0], d[5], d[3], d[4], d[2]};
  const FormationDeviation f = ComputeFormationDeviation(p[3], followers, offsets);
  EXPECT_NEAR(f.w_m2.x(), 323.02, 0.01);
  EXPECT_NEAR(f.w_m2.y(), 357.29, 0.01);
  EXPECT_NEAR(f.w_m2.z(), 1162.68, 0.01);
}

TEST(Formation, RateMatrixMatchesFiniteDifference) {
  // dw/dt = B_0 dV_0 + sum B_i dV_i (14), against w evaluated along straight lines.
  const std::vector<Eigen::Vector3d> f0{{10, -3, 2}, {-4, 8, 1}, {6, 6, -5}};
  const std::vector<Eigen::Vector3d> d{{5, 0, 0}, {-5, 5, 0}, {0, -5, 1}};
  const Eigen::Vector3d x0(1, 2, 3), v0(0.5, -1.0, 0.2);
  const std::vector<Eigen::Vector3d> v{{1, 0, 0.3}, {-0.2, 0.4, 0}, {0.7, -0.7, 0.1}};
  const FormationDeviation e = ComputeFormationDeviation(x0, f0, d);
  Eigen::Vector3d rate = e.b_leader_m.cwiseProduct(v0);
  for (size_t i = 0; i < f0.size(); ++i) rate += e.b_follower_m[i].cwiseProduct(v[i]);
  const double h = 1e-5;
  auto w_at = [&](double t) {
    std::vector<Eigen::Vector3d> f(f0.size());
    for (size_t i = 0; i < f0.size(); ++i) f[i] = f0[i] + t * v[i];
    return ComputeFormationDeviation(x0 + t * v0, f, d).w_m2;
  };
  const Eigen::Vector3d fd = (w_at(h) - w_at(-h)) / (2 * h);
  EXPECT_NEAR((fd - rate).cwiseAbs().maxCoeff(), 0.0, 1e-8);
}

TEST(Formation, ZeroAtTheTargetShape) {
  const Eigen::Vector3d leader(100, 50, 500);
  const auto d = test::PaperSlots();
  std::vector<Eigen::Vector3d> followers;
  for (const auto& di : d) followers.push_back(leader + di);
  const FormationDeviation f = ComputeFormationDeviation(leader, followers, d);
  EXPECT_EQ(f.w_m2, Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace uavform
