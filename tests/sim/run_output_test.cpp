#include "sim/run_output.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_util.hpp"

namespace uavform {
namespace {

namespace fs = std::filesystem;

TEST(RunOutput, WritesTheDocumentedSchema) {
  Scenario s = test::PaperScene();
  s.t_end_s = 2.0;
  const SimulationResult r = RunClosedLoop(s);
  const fs::path dir = fs::temp_directory_path() / "uavform_run_output_test";
  fs::remove_all(dir);
  WriteRunOutputs(dir, s, r);

  std::ifstream traj(dir / "trajectory.csv");
  std::string header;
  std::getline(traj, header);
  EXPECT_EQ(header, kTrajectoryHeader);
  int rows = 0;
  std::string line, first;
  while (std::getline(traj, line)) {
    if (rows == 0) first = line;
    ++rows;
  }
  EXPECT_EQ(rows, 7 * 101);  // 0..2 s at 50 Hz
  EXPECT_EQ(first.rfind("0,s1,follower,2,38.38,21.82,512.38,30.45,", 0), 0u) << first;

  std::ifstream wf(dir / "w.csv");
  std::getline(wf, header);
  EXPECT_EQ(header, kWHeader);

  std::ifstream js(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  for (const char* key : {"scene", "leader", "assignment", "assignment_cost_m", "optimal_assignment",
                          "optimal_assignment_cost_m", "w0_m2", "t_converged_s", "w_final_m2", "min_separation_m",
                          "trim", "pi_iterations", "pi_unconverged_calls", "input_saturation_fraction",
                          "relative_frame", "t_end_s", "wall_time_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["leader"], "s4");
  EXPECT_EQ(j["assignment"]["s1"], 2);
  EXPECT_EQ(j["assignment"]["s4"], 0);
  EXPECT_EQ(j["optimal_assignment"]["s1"], 1);
  EXPECT_TRUE(j["t_converged_s"].is_null());
  EXPECT_TRUE(j["trim"].contains("alpha_deg") && j["trim"].contains("thrust_N"));
  EXPECT_TRUE(j["pi_iterations"].contains("mean") && j["pi_iterations"].contains("max"));
  EXPECT_EQ(j["relative_frame"]["origin_m"][0], 500.0);
  // No temporary file is left behind.
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_NE(e.path().filename().string()[0], '.');
  fs::remove_all(dir);
}

TEST(RunOutput, UnwritableFolderIsAClearError) {
  Scenario s = test::PaperScene();
  s.t_end_s = 0.1;
  const SimulationResult r = RunClosedLoop(s);
  const fs::path file = fs::temp_directory_path() / "uavform_not_a_dir";
  std::ofstream(file) << "x";
  try {
    WriteRunOutputs(file / "sub", s, r);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create output folder"), std::string::npos) << e.what();
  }
  fs::remove(file);
}

}  // namespace
}  // namespace uavform
