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

}  // namespace
}  // namespace uavform::render
