// run/run_summary.hpp: summary.json typed. Every key the output format
// documents is written from its member and read back into it; absent,
// null and a value stay apart; the reader ignores keys it does not know.

#include "run/run_summary.hpp"
#include "run/run_error.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <set>

namespace uavform::run {
namespace {

// The keys of docs/output-format.md's summary.json table, as dotted paths.
const std::set<std::string> kDocumentedKeys = {
    "scene", "description", "status", "status_message", "t_stop_s", "leader", "assignment", "assignment_cost_m",
    "assignment_pinned", "assignment_solver", "optimal_leader", "optimal_assignment", "optimal_assignment_cost_m",
    "slots_m", "w0_m2", "w_final_m2", "converged_w_m2", "t_converged_s", "t_converged_1m2_s", "min_separation_m",
    "min_separation_t_s", "trim.alpha_deg", "trim.thrust_N", "trim.V_mps", "trim.residual_mps2", "pi_iterations.mean",
    "pi_iterations.max", "pi_unconverged_calls", "sng_calls", "input_saturation_fraction", "input_limits.thrust_min_N",
    "input_limits.thrust_max_N", "input_limits.alpha_min_deg", "input_limits.alpha_max_deg", "input_limits.bank_max_deg",
    "airframe.length_m", "airframe.semi_span_m", "airframe.cg_fraction", "relative_frame.origin_m",
    "relative_frame.velocity_mps", "t_end_s", "control_rate_hz", "output_rate_hz", "scene_source", "settings.q_leader",
    "settings.r_leader", "settings.q_follower", "settings.r_follower", "settings.c", "settings.d", "settings.chi0",
    "settings.kp", "settings.kd", "settings.actuator_tau_s", "settings.cruise_velocity_mps", "settings.weight_scale",
    "settings.tolerance", "settings.dv_max_mps", "settings.altitude_m", "settings.rtol", "settings.max_iterations",
    "settings.limiter", "settings.chi0_start", "settings.integrator", "wall_time_s", "integrator.method",
    "integrator.steps", "integrator.rhs_evals", "cvode.steps", "cvode.rhs_evals", "command", "min_separation_pair",
    "atmosphere.wind_steady_mps", "atmosphere.wind_shear", "atmosphere.wind_z0_m", "atmosphere.ground_altitude_m",
    "atmosphere.turbulence_model", "atmosphere.turbulence_w20_mps", "atmosphere.turbulence_field",
    "atmosphere.turbulence_seed", "atmosphere.gust_start_s", "atmosphere.gust_length_m", "atmosphere.gust_amplitude_mps",
    "safety.enabled", "safety.min_distance_m", "safety.sensing_radius_m", "safety.alpha1_per_s", "safety.alpha2_per_s",
    "safety.tau_v_s", "safety.leader_share", "safety.stall_margin_mps", "safety_active_fraction",
    "safety_infeasible_samples", "controller.kind", "controller.gain_per_s"};

RunSummary Full() {
  RunSummary s;
  const Eigen::Vector3d v(1.5, -2.25, 3e-7);
  s.scene = "paper";
  s.description = "d";
  s.status = "completed";
  s.status_message = "";
  s.t_stop_s = 60;
  s.leader = "s4";
  s.assignment = SlotMap{{"s4", 0}, {"s1", 2}};
  s.assignment_cost_m = 147.36;
  s.assignment_pinned = true;
  s.assignment_solver = "exhaustive";
  s.optimal_leader = "s4";
  s.optimal_assignment = SlotMap{{"s4", 0}, {"s1", 1}};
  s.optimal_assignment_cost_m = 138.96;
  s.slots_m = std::vector<Eigen::Vector3d>{{30, 0, 0}, {20, 20, 0}};
  s.w0_m2 = Eigen::Vector3d(323.02, 357.28, 1162.68);
  s.converged_w_m2 = 1;
  s.t_converged_s = std::optional<double>(26.32);
  s.t_converged_1m2_s = std::optional<double>(26.32);
  s.w_final_m2 = std::optional<Eigen::Vector3d>(v.cwiseAbs());
  s.min_separation_m = 11.14;
  s.min_separation_t_s = 3.2;
  s.trim = {5.237, 69.11, 30.45, 1e-12};
  s.pi_iterations_mean = 38.2;
  s.pi_iterations_max = 100;
  s.pi_unconverged_calls = 0;
  s.sng_calls = 3001;
  s.input_saturation_fraction = 0.25;
  s.input_limits = {0, 400, -10, 15, 45};
  s.relative_origin_m = Eigen::Vector3d(500, 0, 0);
  s.relative_velocity_mps = Eigen::Vector3d(30.45, 0, 0);
  s.length_m = 3.048;
  s.semi_span_m = 1.829;
  s.cg_fraction = 0.37;
  s.scene_source = "scenes/paper_hexagon.toml";
  SettingsSummary& g = s.settings;
  g.q_leader = g.r_leader = g.q_follower = g.r_follower = g.c = g.d = g.chi0 = g.kp = g.kd = g.actuator_tau_s = v;
  g.cruise_velocity_mps = Eigen::Vector3d(30.45, 0, 0);
  g.weight_scale = 0.1;
  g.tolerance = 1e-5;
  g.dv_max_mps = 3;
  g.altitude_m = 500;
  g.rtol = 1e-6;
  g.max_iterations = 100;
  g.limiter = "tanh";
  g.chi0_start = "fixed";
  g.integrator = "cvode";
  s.t_end_s = 60;
  s.control_rate_hz = 50;
  s.output_rate_hz = 50;
  s.wall_time_s = 0.04;
  s.integrator_method = "cvode";
  s.integrator_steps = 11420;
  s.integrator_rhs_evals = 26000;
  s.cvode_steps = 1;
  s.cvode_rhs_evals = 2;
  s.command = std::vector<std::string>{"uavform", "simulate"};
  s.min_separation_pair = std::vector<std::string>{"s2", "s3"};
  s.atmosphere = {Eigen::Vector3d(0, 5, 0), "log", 0.6096, 0.0, "dryden", 15.43, "frozen", 7,
                  std::vector<double>{10}, std::vector<double>{120}, std::vector<Eigen::Vector3d>{{0, 3.5, 0}}};
  s.safety = {true, 7.0, 60.0, 2.0, 2.0, 1.0, 0.1, 2.0};
  s.controller_kind = "sng";
  s.controller_gain_per_s = 0.2;
  s.safety_active_fraction = 0.015;
  s.safety_infeasible_samples = 0;
  return s;
}

void DottedKeys(const nlohmann::json& j, const std::string& prefix, std::set<std::string>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    // Objects of fixed members are walked; a slot map is one key.
    const bool walk = it.value().is_object() && it.key() != "assignment" && it.key() != "optimal_assignment";
    if (walk) {
      DottedKeys(it.value(), prefix + it.key() + ".", out);
    } else {
      out.insert(prefix + it.key());
    }
  }
}

TEST(RunSummary, EveryDocumentedKeyIsWrittenFromItsMember) {
  const nlohmann::json j = nlohmann::json::parse(SummaryJson(Full()));
  std::set<std::string> keys;
  DottedKeys(j, "", keys);
  EXPECT_EQ(keys, kDocumentedKeys);
  EXPECT_EQ(j["trim"]["alpha_deg"].get<double>(), 5.237);
  EXPECT_TRUE(j["pi_iterations"]["max"].is_number_integer());
  EXPECT_TRUE(j["assignment_pinned"].is_boolean());
  EXPECT_EQ(j["assignment"]["s1"].get<int>(), 2);
  EXPECT_EQ(j["slots_m"][1][1].get<double>(), 20.0);
  // An empty summary writes an empty object.
  EXPECT_EQ(SummaryJson(RunSummary{}), "{}\n");
}

TEST(RunSummary, WhatIsWrittenReadsBackToTheSameBytesAndValues) {
  const std::string text = SummaryJson(Full());
  const RunSummary back = ParseSummary(text, "summary.json", {{"s4", true, 0}, {"s1", false, 2}});
  EXPECT_EQ(SummaryJson(back), text);
  EXPECT_EQ(*back.w_final_m2, Full().w_final_m2);
  EXPECT_EQ(back.settings.chi0->z(), 3e-7);
  EXPECT_EQ(*back.command, (std::vector<std::string>{"uavform", "simulate"}));
}

TEST(RunSummary, AbsentNullAndAValueStayApart) {
  const RunSummary absent = ParseSummary("{}", "s.json", {});
  EXPECT_FALSE(absent.t_converged_s.has_value());
  const RunSummary never = ParseSummary(R"({"t_converged_s": null, "w_final_m2": null})", "s.json", {});
  ASSERT_TRUE(never.t_converged_s.has_value());
  EXPECT_FALSE(never.t_converged_s->has_value());
  EXPECT_FALSE(never.w_final_m2->has_value());
  EXPECT_EQ(SummaryJson(never), "{\n  \"t_converged_s\": null,\n  \"w_final_m2\": null\n}\n");
  const RunSummary at = ParseSummary(R"({"t_converged_s": 12.5})", "s.json", {});
  EXPECT_EQ(**at.t_converged_s, 12.5);
}

TEST(RunSummary, UnknownKeysAreIgnoredAndBadOnesNamed) {
  const RunSummary s = ParseSummary(R"({"from_another_program": [1, 2], "settings": {"extra": 1, "rtol": 0.001}})", "s.json", {});
  EXPECT_EQ(*s.settings.rtol, 0.001);
  ASSERT_EQ(SettingEntries(s.settings).size(), 1u);
  EXPECT_EQ(SettingEntries(s.settings)[0].shown, "0.001");
  try {
    ParseSummary("{\n  \"trim\": {\n    \"V_mps\": -1\n  }\n}", "s.json", {});
    FAIL();
  } catch (const RunFolderError& e) {
    EXPECT_EQ(std::string(e.what()), "s.json:3: trim.V_mps: -1 is outside [0, 1e5]");
  }
  try {
    ParseSummary(R"({"leader": "s9"})", "s.json", {{"s4", true, 0}});
    FAIL();
  } catch (const RunFolderError& e) {
    EXPECT_EQ(std::string(e.what()), "s.json:1: leader: \"s9\", but the leader in trajectory.csv is s4");
  }
}

TEST(RunSummary, SettingEntriesAreInKeyOrderWithExactAndShownValues) {
  SettingsSummary g;
  g.limiter = "tanh";
  g.kp = Eigen::Vector3d(3000, 1, 10);
  g.tolerance = 1e-5;
  const std::vector<SettingEntry> e = SettingEntries(g);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].key, "kp");
  EXPECT_EQ(e[0].shown, "[3000, 1, 10]");
  EXPECT_EQ(e[1].key, "limiter");
  EXPECT_EQ(e[1].exact, "\"tanh\"");
  EXPECT_EQ(e[2].shown, "1e-05");
}

}  // namespace
}  // namespace uavform::run
