#include "render/run_data.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "render_test_util.hpp"

namespace uavform::render {
namespace {

std::string ErrorOf(const std::filesystem::path& dir) {
  try {
    LoadRunFolder(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(RunData, ReadsAHandWrittenRunAndInterpolates) {
  const auto dir = test::TempDir("rundata");
  test::WriteHandRun(dir, {{"a", true, 0, {0, 0, 500}, {30, 0, 0}, 0, 0, 0.09, 0},
                           {"b", false, 1, {-10, 10, 500}, {30, 3, 0}, 0, 0.1, 0.09, 0.2}},
                     {{-10, 10, 0}});
  const RunData r = LoadRunFolder(dir);
  ASSERT_EQ(r.uavs.size(), 2u);
  EXPECT_TRUE(r.uavs[0].leader);
  EXPECT_EQ(r.uavs[1].slot, 1);
  EXPECT_DOUBLE_EQ(r.t_end_s, 2.0);
  EXPECT_EQ(r.slots_m.size(), 1u);
  const TrackSample s = SampleAt(r.uavs[1], 0.55);
  EXPECT_NEAR(s.position_m.x(), -10 + 30 * 0.55, 1e-9);
  EXPECT_NEAR(s.position_m.y(), 10 + 3 * 0.55, 1e-9);
  std::filesystem::remove_all(dir);
}

TEST(RunData, HeadingInterpolatesAcrossTheWrap) {
  UavTrack t;
  t.samples = {{0.0, Eigen::Vector3d::Zero(), 30, 0, 3.1, 0, 0, 0}, {1.0, Eigen::Vector3d::Zero(), 30, 0, -3.1, 0, 0, 0}};
  // Halfway between 3.1 and -3.1 the short way round is pi, not 0.
  EXPECT_NEAR(std::abs(SampleAt(t, 0.5).psi_rad), M_PI, 1e-9);
}

TEST(RunData, BadFilesNameTheFileAndLine) {
  const auto dir = test::TempDir("badrun");
  const std::string header =
      "t_s,uav,role,slot,x_m,y_m,z_m,V_mps,gamma_rad,psi_rad,thrust_N,alpha_rad,sigma_rad\n";
  const std::string row = "0,a,leader,0,0,0,500,30,0,0,70,0.09,0\n";
  const auto csv = (dir / "trajectory.csv").string();
  std::ofstream(dir / "trajectory.csv") << "t_s,uav,role,slot,x_m,y_m,z_m\n0,a,leader,0,0,0,500\n";
  EXPECT_EQ(ErrorOf(dir), csv + ":1: missing column \"V_mps\"");
  std::ofstream(dir / "trajectory.csv") << header << row << "0.1,a,leader,0,3,0";
  EXPECT_EQ(ErrorOf(dir), csv + ":3: expected 13 fields, got 6 (truncated file?)");
  std::ofstream(dir / "trajectory.csv") << header << row << "0.1,a,leader,0,nan,0,500,30,0,0,70,0.09,0\n";
  EXPECT_EQ(ErrorOf(dir), csv + ":3: column x_m: value is not finite");
  std::ofstream(dir / "trajectory.csv") << header << row << "0.1,a,leader,0,abc,0,500,30,0,0,70,0.09,0\n";
  EXPECT_EQ(ErrorOf(dir), csv + ":3: column x_m: \"abc\" is not a number");
  std::filesystem::remove_all(dir);
  EXPECT_NE(ErrorOf(dir).find("cannot read trajectory"), std::string::npos);
}

}  // namespace
}  // namespace uavform::render
