#include "render/pose.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace uavform::render {
namespace {

TEST(Pose, PositiveBankTiltsLiftTowardPlusY) {
  // Equation (6): sigma > 0 turns toward +y. The lift (body +z) must lean there.
  const Eigen::Vector3f up = AttitudeMatrix(0.0, 0.0, 0.3) * Eigen::Vector3f::UnitZ();
  EXPECT_NEAR(up.y(), std::sin(0.3f), 1e-6f);
  EXPECT_NEAR(up.z(), std::cos(0.3f), 1e-6f);
  // ... and the left (+y) wing goes down.
  EXPECT_LT((AttitudeMatrix(0.0, 0.0, 0.3) * Eigen::Vector3f::UnitY()).z(), 0.0f);
}

TEST(Pose, HeadingAndPitch) {
  const Eigen::Vector3f nose = AttitudeMatrix(M_PI / 2, 0.1, 0.0) * Eigen::Vector3f::UnitX();
  EXPECT_NEAR(nose.x(), 0.0f, 1e-6f);
  EXPECT_NEAR(nose.y(), std::cos(0.1f), 1e-6f);  // psi = 90 deg points the nose along +y
  EXPECT_NEAR(nose.z(), std::sin(0.1f), 1e-6f);  // positive theta raises it
}

TEST(Pose, DrawnAttitudeWithoutStretchIsTheTrueAttitudeInTheCruiseFrame) {
  const Eigen::Matrix3f drawn = DrawnAttitude(2.0, -0.2, 0.09, 0.4, 0.5, 1.0);
  const Eigen::Matrix3f truth = AttitudeMatrix(1.5, -0.11, 0.4);
  EXPECT_LT((drawn - truth).cwiseAbs().maxCoeff(), 1e-6f);
}

TEST(Pose, DrawnAttitudePointsTheNoseAlongTheStretchedVelocity) {
  // Heading 0.3 rad in a display frame turned by 0.1 rad, descending 0.2 rad,
  // cross-track and vertical stretched x5, no angle of attack: the nose is
  // the velocity (cos g cos 0.2, cos g sin 0.2, sin g) with its last two
  // components times 5, normalised.
  const double g = -0.2, d = 0.2, k = 5;
  const Eigen::Vector3f v = Eigen::Vector3f(std::cos(g) * std::cos(d), k * std::cos(g) * std::sin(d), k * std::sin(g)).normalized();
  const Eigen::Vector3f nose = DrawnAttitude(0.3, g, 0.0, 0.0, 0.1, k) * Eigen::Vector3f::UnitX();
  EXPECT_LT((nose - v).norm(), 1e-6f);
  // The wings stay level without bank.
  EXPECT_NEAR((DrawnAttitude(0.3, g, 0.0, 0.0, 0.1, k) * Eigen::Vector3f::UnitY()).z(), 0.0f, 1e-6f);
}

}  // namespace
}  // namespace uavform::render
