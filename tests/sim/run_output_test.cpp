#include "sim/run_output.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "run/run_data.hpp"
#include "run/schema.hpp"
#include "sim/formation.hpp"
#include "test_util.hpp"
#include "../test_files.hpp"

#include <unistd.h>

namespace uavform {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::TempDir;

TEST(RunOutput, WritesTheDocumentedSchema) {
  Scenario s = test::PaperScene();
  s.t_end_s = 2.0;
  const TempDir tmp("run_output");
  const fs::path dir = tmp / "run";
  SimulateToFolder(dir, s);

  std::ifstream traj(dir / "trajectory.csv");
  std::string header;
  std::getline(traj, header);
  EXPECT_EQ(header, run::HeaderLine(run::kTrajectoryColumns));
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
  EXPECT_EQ(header, run::HeaderLine(run::kWColumns));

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
}

TEST(RunOutput, UnwritableFolderIsAClearError) {
  Scenario s = test::PaperScene();
  s.t_end_s = 0.1;
  const TempDir tmp("not_a_dir");
  const fs::path file = tmp / "file";
  std::ofstream(file) << "x";
  try {
    SimulateToFolder(file / "sub", s);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create output folder"), std::string::npos) << e.what();
  }
}

// trajectory.csv holds every double exactly: w recomputed from its positions
// agrees with w.csv far from the origin too. With 10 significant digits,
// scene B moved by 1e6 m would give w_x = 0.000720 against 0.000736.
TEST(RunOutput, CsvRoundTripsEveryDouble) {
  Scenario s = test::PaperScene();
  s.t_end_s = 40.0;
  s.relative_origin_m += Eigen::Vector3d(1e6, -1e6, 0);
  for (UavSpec& u : s.uavs) u.position_m += Eigen::Vector3d(1e6, -1e6, 0);
  const TempDir tmp("run_output_far");
  const fs::path dir = tmp / "run";
  const SimulationResult r = SimulateToFolder(dir, s);
  const run::RunData run = run::LoadRunFolder(dir);
  // w recomputed from the positions in the file (eq. (13)) against w.csv, at
  // the end where w is small and cancellation is worst.
  const size_t k = run.w_t_s.size() - 1;
  const int leader = run.leader_index();
  std::vector<Eigen::Vector3d> followers, offsets;
  for (size_t u = 0; u < run.uavs.size(); ++u) {
    if (static_cast<int>(u) == leader) continue;
    followers.push_back(run.uavs[u].samples[k].position_m);
    offsets.push_back(s.slots_m[run.uavs[u].slot - 1]);
  }
  const FormationDeviation fe = ComputeFormationDeviation(run.uavs[leader].samples[k].position_m, followers, offsets);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(fe.w_m2[a], run.w_m2[k][a], 1e-12 * 1e6 * 1e3) << "axis " << a;  // round-off of 1e6-m differences only
    EXPECT_DOUBLE_EQ(run.w_m2[k][a], (*r.w_final_m2)[a]);
  }
}

}  // namespace
}  // namespace uavform
