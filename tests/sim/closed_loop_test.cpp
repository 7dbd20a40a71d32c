#include "sim/closed_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "sim/autopilot.hpp"
#include "sim/scene_file.hpp"
#include "sim/sng.hpp"
#include "sim/units.hpp"
#include "test_util.hpp"

namespace uavform {
namespace {

// The paper scenario is simulated once and shared by the tests below.
class PaperHexagon : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new Scenario(test::PaperScene());
    rec_ = new SampleRecorder;
    result_ = new SimulationResult(RunClosedLoop(*scene_, rec_));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete rec_;
    delete scene_;
  }
  static int IndexAt(double t_s) { return static_cast<int>(std::lround(t_s * scene_->output_rate_hz)); }
  static Scenario* scene_;
  static SampleRecorder* rec_;
  static SimulationResult* result_;
};
Scenario* PaperHexagon::scene_ = nullptr;
SampleRecorder* PaperHexagon::rec_ = nullptr;
SimulationResult* PaperHexagon::result_ = nullptr;

TEST_F(PaperHexagon, InitialDeviationLeaderAndCosts) {
  const SimulationResult& r = *result_;
  EXPECT_NEAR(r.w0_m2.x(), 323.02, 0.01);
  EXPECT_NEAR(r.w0_m2.y(), 357.28, 0.01);
  EXPECT_NEAR(r.w0_m2.z(), 1162.68, 0.01);
  EXPECT_EQ(scene_->uavs[r.plan.used.leader].id, "s4");
  EXPECT_NEAR(r.plan.optimal.cost_m, 138.96, 0.01);
  EXPECT_NEAR(r.plan.used.cost_m, 147.36, 0.01);
}

TEST_F(PaperHexagon, ConvergesBeforeThePaperAndStaysConverged) {
  const SimulationResult& r = *result_;
  ASSERT_EQ(r.status, RunStatus::kCompleted) << r.status_message;
  ASSERT_TRUE(r.t_converged_s.has_value());
  EXPECT_LE(*r.t_converged_s, 33.54);  // the paper's time
  const Eigen::Vector3d w40 = rec_->w_m2[IndexAt(40.0)];
  EXPECT_DOUBLE_EQ(rec_->t_s[IndexAt(40.0)], 40.0);
  EXPECT_LE(w40.maxCoeff(), 1.0) << w40.transpose();
  EXPECT_GE(r.min_separation_m, 8.0);
  EXPECT_EQ(r.pi_unconverged_calls, 0);
}

TEST_F(PaperHexagon, NoNonFiniteValueAnywhere) {
  for (const UavSample& s : rec_->samples) {
    for (double v : {s.state.x_m, s.state.y_m, s.state.z_m, s.state.V_mps, s.state.gamma_rad, s.state.psi_rad,
                     s.input.thrust_N, s.input.alpha_rad, s.input.sigma_rad}) {
      ASSERT_TRUE(std::isfinite(v));
    }
    ASSERT_TRUE(s.dv_raw_mps.allFinite() && s.dv_cmd_mps.allFinite());
  }
  for (const auto& w : rec_->w_m2) ASSERT_TRUE(w.allFinite());
}

TEST_F(PaperHexagon, InputsStayInsideTheirLimitsAndReturnToTrim) {
  const InputLimits& l = scene_->limits;
  for (const UavSample& s : rec_->samples) {
    ASSERT_GE(s.input.thrust_N, l.thrust_min_N);
    ASSERT_LE(s.input.thrust_N, l.thrust_max_N);
    ASSERT_GE(s.input.alpha_rad, l.alpha_min_rad);
    ASSERT_LE(s.input.alpha_rad, l.alpha_max_rad);
    ASSERT_LE(std::abs(s.input.sigma_rad), l.sigma_max_rad);
  }
  const Trim& trim = result_->trim;
  const int k60 = IndexAt(60.0);
  for (int u = 0; u < result_->n_uav(); ++u) {
    const UavInput& in = rec_->at(k60, u).input;
    EXPECT_NEAR(in.thrust_N, trim.thrust_N, 0.02 * trim.thrust_N) << scene_->uavs[u].id;
    EXPECT_NEAR(RadToDeg(in.alpha_rad), RadToDeg(trim.alpha_rad), 0.1) << scene_->uavs[u].id;
    EXPECT_LT(std::abs(RadToDeg(in.sigma_rad)), 0.5) << scene_->uavs[u].id;
  }
}

TEST_F(PaperHexagon, FiniteDifferenceOfWMatchesSumOfBTimesDeltaV) {
  // (14) along the simulated trajectory: dV_i = V_i - Vbar from each state.
  const SimulationResult& r = *result_;
  const SampleRecorder& rec = *rec_;
  const double dt = 1.0 / scene_->output_rate_hz;
  double worst = 0;
  // From 0.2 s on: in the first instants the actuators' transients make w'''
  // large and the central difference itself inaccurate.
  for (int k = 10; k + 1 < static_cast<int>(rec.t_s.size()); k += 7) {
    const FormationDeviation fe = FormationDeviationAt(rec, r, *scene_, k);
    auto dv = [&](int u) {
      const UavState& s = rec.at(k, u).state;
      const Eigen::Vector3d v(s.V_mps * std::cos(s.gamma_rad) * std::cos(s.psi_rad),
                              s.V_mps * std::cos(s.gamma_rad) * std::sin(s.psi_rad), s.V_mps * std::sin(s.gamma_rad));
      return Eigen::Vector3d(v - scene_->cruise_velocity_mps);
    };
    Eigen::Vector3d rate = fe.b_leader_m.cwiseProduct(dv(r.plan.used.leader));
    int j = 0;
    for (int u = 0; u < r.n_uav(); ++u) {
      if (u == r.plan.used.leader) continue;
      rate += fe.b_follower_m[j++].cwiseProduct(dv(u));
    }
    const Eigen::Vector3d fd = (rec.w_m2[k + 1] - rec.w_m2[k - 1]) / (2 * dt);
    // Central differences err by O(dt^2 w'''); allow 1 % of the rate plus a floor.
    const Eigen::Vector3d err = (fd - rate).cwiseAbs();
    for (int a = 0; a < 3; ++a) {
      EXPECT_LE(err[a], 0.01 * std::abs(rate[a]) + 0.05) << "t = " << rec.t_s[k] << " axis " << a;
      worst = std::max(worst, err[a]);
    }
  }
  RecordProperty("worst_abs_error_m2ps", std::to_string(worst));
}

// Largest position difference (m) between two recordings of the same scene.
double WorstPositionDifference_m(const SampleRecorder& a, const SampleRecorder& b) {
  double worst = 0;
  for (size_t i = 0; i < a.samples.size(); ++i) {
    const UavState &p = a.samples[i].state, &q = b.samples[i].state;
    worst = std::max({worst, std::abs(p.x_m - q.x_m), std::abs(p.y_m - q.y_m), std::abs(p.z_m - q.z_m)});
  }
  return worst;
}

// The paper scenario integrated by CVODE at rtol = 1e-10: the reference for
// the integrators at their default tolerance. Computed once, on first use.
const std::pair<SimulationResult, SampleRecorder>& TightReference(const Scenario& scene) {
  static const auto* ref = [&scene] {
    Scenario tight = scene;
    tight.rtol = 1e-10;
    tight.integrator = IntegratorKind::kCvode;
    auto* p = new std::pair<SimulationResult, SampleRecorder>;
    p->first = RunClosedLoop(tight, &p->second);
    return p;
  }();
  return *ref;
}

TEST_F(PaperHexagon, DefaultToleranceAgreesWithATightIntegration) {
  // With the default CVODE at rtol = 1e-6 the positions stayed within 1.7 cm
  // of the reference over the 60 s (the saturated leader amplifies
  // integration error: the commands switch sign on it), and the convergence
  // time was the same sample.
  ASSERT_EQ(scene_->integrator, IntegratorKind::kCvode);
  ASSERT_EQ(scene_->chi0_start, Chi0Start::kFixed);
  const auto& [ref, ref_rec] = TightReference(*scene_);
  const SimulationResult& r = *result_;
  ASSERT_EQ(ref_rec.samples.size(), rec_->samples.size());
  const double worst_m = WorstPositionDifference_m(*rec_, ref_rec);
  RecordProperty("worst_position_difference_m", std::to_string(worst_m));
  EXPECT_LT(worst_m, 0.05);
  ASSERT_TRUE(ref.t_converged_s && r.t_converged_s);
  EXPECT_NEAR(*r.t_converged_s, *ref.t_converged_s, 1.0 / scene_->control_rate_hz + 1e-9);
}

TEST_F(PaperHexagon, DefaultReproducesThePublishedFigures) {
  // docs/paper-comparison.md and the README quote these for the default
  // method (CVODE, chi0 = (1, 1, 1)).
  const SimulationResult& r = *result_;
  ASSERT_TRUE(r.t_converged_1m2_s.has_value());
  EXPECT_NEAR(*r.t_converged_1m2_s, 26.32, 1e-9);
  EXPECT_NEAR(r.min_separation_m, 11.14, 0.005);
  EXPECT_NEAR(r.min_separation_t_s, 8.48, 1e-9);
}

TEST_F(PaperHexagon, ArkodeAgreesWithATightCvodeIntegration) {
  // ARKODE's Bogacki-Shampine pair at the default rtol = 1e-6 against CVODE
  // (Adams, another method) at 1e-10: measured 0.1 mm over the 60 s; the
  // bound is 1 mm (with rtol 1e-3 it was 5.4 mm). Same convergence sample and closest approach.
  Scenario arkode = *scene_;
  arkode.integrator = IntegratorKind::kArkode;
  SampleRecorder rec;
  const SimulationResult r = RunClosedLoop(arkode, &rec);
  const auto& [ref, ref_rec] = TightReference(*scene_);
  ASSERT_EQ(ref_rec.samples.size(), rec.samples.size());
  const double worst_m = WorstPositionDifference_m(rec, ref_rec);
  RecordProperty("worst_position_difference_m", std::to_string(worst_m));
  EXPECT_LT(worst_m, 1e-3);
  ASSERT_TRUE(ref.t_converged_s && r.t_converged_s);
  EXPECT_NEAR(*r.t_converged_s, *ref.t_converged_s, 1e-9);
  EXPECT_NEAR(r.min_separation_m, ref.min_separation_m, 1e-4);
  EXPECT_NEAR(r.min_separation_t_s, ref.min_separation_t_s, 1e-9);
}

TEST_F(PaperHexagon, PreviousChiReachesTheSameFixedPointInFewerIterations) {
  // At every recorded control sample of the default run (output and control
  // rates are both 50 Hz), Algorithm 1 is started from the costates it
  // converged to at the sample before, at that sample's state. Its policy
  // must be that of the cold start from chi0 = (1, 1, 1), which the run
  // recorded, within what the stopping rule allows, and take fewer
  // iterations.
  ASSERT_EQ(scene_->output_rate_hz, scene_->control_rate_hz);
  const SimulationResult& r = *result_;
  const GameWeights g = scene_->scaled_weights();
  const int leader = r.plan.used.leader;
  std::vector<int> followers;
  for (int u = 0; u < r.n_uav(); ++u) {
    if (u != leader) followers.push_back(u);
  }
  SngWarmStart warm;
  long cold_iterations = 0, warm_iterations = 0;
  double worst_mps = 0;
  const int n_samples = static_cast<int>(rec_->t_s.size());
  for (int k = 0; k < n_samples; ++k) {
    const FormationDeviation fe = FormationDeviationAt(*rec_, r, *scene_, k);
    const SngResult cold = SolveSng(fe, g, scene_->sng);
    const SngResult hot = SolveSng(fe, g, scene_->sng, k > 0 ? &warm : nullptr);
    ASSERT_TRUE(hot.converged) << "t = " << rec_->t_s[k];
    // The cold solve repeats what the run did.
    ASSERT_EQ(cold.policy.dv_leader_mps, rec_->at(k, leader).dv_raw_mps) << "t = " << rec_->t_s[k];
    worst_mps = std::max(worst_mps, (hot.policy.dv_leader_mps - cold.policy.dv_leader_mps).cwiseAbs().maxCoeff());
    for (size_t j = 0; j < followers.size(); ++j) {
      worst_mps = std::max(worst_mps, (hot.policy.dv_follower_mps[j] - cold.policy.dv_follower_mps[j]).cwiseAbs().maxCoeff());
    }
    cold_iterations += cold.iterations;
    warm_iterations += hot.iterations;
    warm.chi_leader = hot.chi_leader;
    warm.chi_follower = hot.chi_follower;
  }
  const double cold_mean = static_cast<double>(cold_iterations) / n_samples;
  const double warm_mean = static_cast<double>(warm_iterations) / n_samples;
  RecordProperty("worst_policy_difference_mps", std::to_string(worst_mps));
  RecordProperty("iterations_cold", std::to_string(cold_mean));
  RecordProperty("iterations_previous", std::to_string(warm_mean));
  // Measured: 0.55 mm/s at worst (the raw commands reach 1.1 km/s), 38.2
  // iterations a call from (1, 1, 1), 18.4 from the previous sample.
  EXPECT_LT(worst_mps, 2e-3);
  EXPECT_LT(warm_mean, 0.6 * cold_mean) << "cold " << cold_mean << ", previous " << warm_mean;
}

TEST_F(PaperHexagon, PreviousChiFliesTheSameFormation) {
  // The whole closed loop with chi0 = "previous": the commands differ from
  // the default's only within Algorithm 1's tolerance, so the trajectory,
  // the convergence time and the closest approach must be the default's.
  Scenario previous = *scene_;
  previous.chi0_start = Chi0Start::kPrevious;
  SampleRecorder rec;
  const SimulationResult r = RunClosedLoop(previous, &rec);
  ASSERT_EQ(rec.samples.size(), rec_->samples.size());
  const double worst_m = WorstPositionDifference_m(rec, *rec_);
  RecordProperty("worst_position_difference_m", std::to_string(worst_m));
  RecordProperty("iterations_mean", std::to_string(r.pi_iterations_mean));
  EXPECT_LT(worst_m, 0.05);
  ASSERT_TRUE(r.t_converged_s && result_->t_converged_s);
  EXPECT_NEAR(*r.t_converged_s, *result_->t_converged_s, 1.0 / scene_->control_rate_hz + 1e-9);
  EXPECT_NEAR(r.min_separation_m, result_->min_separation_m, 0.01);
  EXPECT_EQ(r.pi_unconverged_calls, 0);
  EXPECT_LT(r.pi_iterations_mean, 0.6 * result_->pi_iterations_mean);
}

TEST_F(PaperHexagon, InputSaturationFractionMatchesARecountFromTheSamples) {
  // Every output sample here is also a control sample, recorded after the
  // new command: recount the clipped inputs from the recorded state, input
  // and command with the autopilot's own functions.
  ASSERT_EQ(scene_->output_rate_hz, scene_->control_rate_hz);
  const Scenario& s = *scene_;
  const double cruise = s.cruise_velocity_mps.norm();
  const UavInput trim{result_->trim.thrust_N, result_->trim.alpha_rad, 0.0};
  long clipped = 0, checks = 0;
  for (size_t k = 0; k < rec_->t_s.size(); ++k) {
    for (int u = 0; u < result_->n_uav(); ++u) {
      const UavSample& x = rec_->at(static_cast<int>(k), u);
      const UavStateRate rate = Dynamics(x.state, x.input, s.airframe, s.environment());
      const FlightPathTarget target = DesiredFlightPath(s.cruise_velocity_mps, x.dv_cmd_mps);
      clipped += AutopilotCommand(x.state, rate, target, cruise, trim, s.gains, s.limits).saturated;
      ++checks;
    }
  }
  EXPECT_EQ(result_->sng_calls * result_->n_uav(), checks);
  EXPECT_GT(clipped, 0);
  EXPECT_DOUBLE_EQ(result_->input_saturation_fraction, static_cast<double>(clipped) / checks);
}

TEST(ClosedLoop, PaperLiteralSettingsRunWithoutCrashing) {
  const Scenario s = LoadSceneFile(test::SourcePath("scenes/paper_literal.toml"));
  SampleRecorder rec;
  const SimulationResult r = RunClosedLoop(s, &rec);
  EXPECT_FALSE(rec.t_s.empty());
  if (r.status != RunStatus::kCompleted) {
    EXPECT_NE(r.status_message.find("UAV "), std::string::npos) << r.status_message;
  }
  // Without the limiter Algorithm 1 asks for hundreds of m/s.
  EXPECT_GT(rec.at(0, 0).dv_cmd_mps.cwiseAbs().maxCoeff(), 100.0);
}

TEST(ClosedLoop, LeavingTheEnvelopeStopsWithAMessageAndKeepsTheTrajectory) {
  // With v_min at 29 m/s, the first UAV told to slow by more than 1.45 m/s
  // leaves the envelope.
  Scenario s = test::PaperScene();
  s.v_min_mps = 29.0;
  s.t_end_s = 30.0;
  SampleRecorder rec;
  const SimulationResult r = RunClosedLoop(s, &rec);
  ASSERT_EQ(r.status, RunStatus::kEnvelopeExit);
  EXPECT_EQ(r.status_message.rfind("UAV s", 0), 0u) << r.status_message;
  EXPECT_NE(r.status_message.find(" left the flight envelope at t = "), std::string::npos) << r.status_message;
  EXPECT_NE(r.status_message.find("fell below v_min_mps = 29"), std::string::npos) << r.status_message;
  EXPECT_LT(r.t_stop_s, s.t_end_s);
  EXPECT_GT(r.t_stop_s, 0.0);
  EXPECT_DOUBLE_EQ(rec.t_s.back(), r.t_stop_s);

  Scenario steep = test::PaperScene();
  steep.gamma_max_rad = DegToRad(3.0);  // the 3 m/s climb commands need about 5.6 deg
  const SimulationResult rs = RunClosedLoop(steep);
  ASSERT_EQ(rs.status, RunStatus::kEnvelopeExit);
  EXPECT_NE(rs.status_message.find("flight-path inclination"), std::string::npos) << rs.status_message;
}

TEST(ClosedLoop, ConvergenceTimeIsRecordedButTheRunContinues) {
  Scenario s = test::PaperScene();
  s.t_end_s = 45.0;
  SampleRecorder rec;
  const SimulationResult r = RunClosedLoop(s, &rec);
  ASSERT_TRUE(r.t_converged_s.has_value());
  EXPECT_LT(*r.t_converged_s, 45.0);
  EXPECT_DOUBLE_EQ(rec.t_s.back(), 45.0);
  // The time recorded is the first control sample with max(w) <= varsigma_2.
  const int k = static_cast<int>(std::lround(*r.t_converged_s * s.output_rate_hz));
  EXPECT_LE(rec.w_m2[k].maxCoeff(), s.converged_w_m2);
  EXPECT_GT(rec.w_m2[k - 1].maxCoeff(), s.converged_w_m2);
}

// Scene B: three UAVs into two slots.
Scenario SceneB() {
  return ParseScene(R"(name = "rot_0"
[simulation]
t_end_s = 20.0
[flight]
cruise_velocity_mps = [30.45, 0.0, 0.0]
relative_origin_m = [0.0, 0.0, 0.0]
[formation]
slots_m = [[-20.0, 20.0, 0.0], [-20.0, -20.0, 0.0]]
[[uav]]
id = "a"
position_m = [0.0, 0.0, 500.0]
[[uav]]
id = "b"
position_m = [-10.0, 5.0, 500.0]
[[uav]]
id = "c"
position_m = [-15.0, -25.0, 505.0]
)",
                    "B.toml");
}

// The run reaches t_end_s even when it is no multiple of the rates: with
// t_end_s = 1.01 and 30/7 Hz rates the last sample is at 1.01 s, not 1.0 s.
TEST(ClosedLoop, TheRunReachesTEnd) {
  Scenario s = SceneB();
  s.t_end_s = 1.01;
  s.control_rate_hz = 30.0;
  s.output_rate_hz = 7.0;
  SampleRecorder rec;
  const SimulationResult r = RunClosedLoop(s, &rec);
  EXPECT_EQ(r.status, RunStatus::kCompleted);
  EXPECT_DOUBLE_EQ(r.t_stop_s, 1.01);
  ASSERT_EQ(rec.t_s.size(), 9u);  // 0, 1/7, ..., 7/7 and 1.01
  EXPECT_DOUBLE_EQ(rec.t_s[7], 1.0);
  EXPECT_DOUBLE_EQ(rec.t_s[8], 1.01);
  // The last sample is the state at 1.01 s: it moved on from 1.0 s at about cruise speed.
  const double dx = rec.at(8, 0).state.x_m - rec.at(7, 0).state.x_m;
  EXPECT_NEAR(dx, 0.01 * 30.45, 0.01 * 5.0);
  EXPECT_EQ(r.output_samples, 9);
}

// A run that leaves the envelope at t = 0 reports the true w(0), and no
// Algorithm 1 call (pi_converged = 0, no iterations), since none ran.
TEST(ClosedLoop, EnvelopeExitAtTZeroReportsW0) {
  Scenario s = SceneB();
  s.uavs[1].speed_mps = 9.0;  // below v_min_mps = 10 from the start
  SampleRecorder rec;
  const SimulationResult r = RunClosedLoop(s, &rec);
  ASSERT_EQ(r.status, RunStatus::kEnvelopeExit);
  EXPECT_DOUBLE_EQ(r.t_stop_s, 0.0);
  // w(0) by hand: leader a (the optimum here), b -> slot 1, c -> slot 2:
  // e_b = X_a - X_b + d_1 = (0+10-20, 0-5+20, 0) = (-10, 15, 0),
  // e_c = X_a - X_c + d_2 = (0+15-20, 0+25-20, -5) = (-5, 5, -5).
  ASSERT_EQ(s.uavs[r.plan.used.leader].id, "a");
  EXPECT_NEAR(r.w0_m2.x(), 0.5 * (100 + 25), 1e-12);
  EXPECT_NEAR(r.w0_m2.y(), 0.5 * (225 + 25), 1e-12);
  EXPECT_NEAR(r.w0_m2.z(), 0.5 * 25, 1e-12);
  ASSERT_EQ(rec.t_s.size(), 1u);
  EXPECT_EQ(rec.w_m2[0], r.w0_m2);
  EXPECT_EQ(rec.pi_iterations[0], 0);
  EXPECT_EQ(rec.pi_converged[0], 0);
  EXPECT_EQ(r.sng_calls, 0);
}

}  // namespace
}  // namespace uavform

namespace uavform {
namespace {

// The paper's scene in a steady wind w at every height: the formation
// converges as in calm air and then flies at the cruise velocity over the
// ground, at the airspeed |V - w|. Ground velocities by central differences
// of the recorded positions, independent of the model's own formula.
void ExpectCruiseOverTheGroundIn(const Eigen::Vector3d& w) {
  Scenario s = test::PaperScene();
  s.atmosphere.wind.steady_mps = w;
  s.t_end_s = 50;
  SampleRecorder rec;
  const SimulationResult r = RunClosedLoop(s, &rec);
  ASSERT_EQ(r.status, RunStatus::kCompleted) << r.status_message;
  ASSERT_TRUE(r.t_converged_s.has_value());
  EXPECT_LT(*r.t_converged_s, 40.0);
  const double airspeed = (s.cruise_velocity_mps - w).norm();
  const double dt = 1.0 / s.output_rate_hz;
  for (int k = static_cast<int>(rec.t_s.size()) - 100; k + 1 < static_cast<int>(rec.t_s.size()); ++k) {
    for (int u = 0; u < rec.n_uav(); ++u) {
      const UavState &a = rec.at(k - 1, u).state, &b = rec.at(k + 1, u).state;
      const Eigen::Vector3d ground = (Eigen::Vector3d(b.x_m, b.y_m, b.z_m) - Eigen::Vector3d(a.x_m, a.y_m, a.z_m)) / (2 * dt);
      ASSERT_LT((ground - s.cruise_velocity_mps).norm(), 0.05) << "UAV " << u << " at t = " << rec.t_s[k];
      ASSERT_NEAR(rec.at(k, u).state.V_mps, airspeed, 0.05) << "UAV " << u << " at t = " << rec.t_s[k];
      ASSERT_EQ(rec.at(k, u).wind_mps, w);
    }
  }
}

TEST(ClosedLoopInWind, ASteadyCrosswindIsFlownAtTheCruiseVelocityOverTheGround) {
  ExpectCruiseOverTheGroundIn({0.0, 5.0, 0.0});
}

TEST(ClosedLoopInWind, ASteadyHeadAndTailWindAreFlownAtTheCruiseVelocityOverTheGround) {
  ExpectCruiseOverTheGroundIn({-5.0, 0.0, 0.0});
  ExpectCruiseOverTheGroundIn({4.0, -3.0, 0.0});
}

TEST(ClosedLoopInWind, CalmAirIsTheCalmModelBitForBit) {
  // A scene with an atmosphere of nothing is the paper's run, every bit.
  Scenario a = test::PaperScene(), b = test::PaperScene();
  a.t_end_s = b.t_end_s = 5;
  b.atmosphere.wind.shear = ShearModel::kLog;  // no steady wind: still calm
  SampleRecorder ra, rb;
  RunClosedLoop(a, &ra);
  RunClosedLoop(b, &rb);
  ASSERT_EQ(ra.samples.size(), rb.samples.size());
  for (size_t i = 0; i < ra.samples.size(); ++i) {
    ASSERT_EQ(ra.samples[i].state.x_m, rb.samples[i].state.x_m);
    ASSERT_EQ(ra.samples[i].state.V_mps, rb.samples[i].state.V_mps);
  }
}

TEST(ClosedLoopInWind, TurbulenceIsReproducibleAndFeltAsAir) {
  Scenario s = test::PaperScene();
  s.t_end_s = 10;
  s.atmosphere.turbulence.model = TurbulenceModel::kDryden;
  s.atmosphere.turbulence.field = TurbulenceField::kPerUav;
  SampleRecorder r1, r2;
  const SimulationResult a = RunClosedLoop(s, &r1);
  const SimulationResult b = RunClosedLoop(s, &r2);
  ASSERT_EQ(a.status, RunStatus::kCompleted) << a.status_message;
  ASSERT_EQ(r1.samples.size(), r2.samples.size());
  double largest = 0;
  for (size_t i = 0; i < r1.samples.size(); ++i) {
    ASSERT_EQ(r1.samples[i].state.x_m, r2.samples[i].state.x_m);
    ASSERT_EQ(r1.samples[i].wind_mps, r2.samples[i].wind_mps);
    largest = std::max(largest, r1.samples[i].wind_mps.norm());
  }
  EXPECT_GT(largest, 0.5);  // moderate turbulence at 500 m: sigma about 2.4 m/s
  s.atmosphere.turbulence.seed = 2;
  SampleRecorder r3;
  RunClosedLoop(s, &r3);
  EXPECT_NE(r3.samples.back().state.x_m, r1.samples.back().state.x_m);
}

}  // namespace
}  // namespace uavform
