#pragma once
/// @file scenario.hpp
/// Everything a closed-loop run needs, as plain values. Scene files
/// (scene_file.hpp) produce a Scenario; tests and benchmarks build one
/// directly. Defaults are the paper's printed values (Tables 1-3, Section 5),
/// except where those do not fly (the thrust gains, autopilot.hpp) and where
/// the paper is silent (command limiter, actuators, input limits, envelope);
/// docs/scene-format.md lists every default beside the paper's value.

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sim/airframe.hpp"
#include "sim/atmosphere.hpp"
#include "sim/baseline_controllers.hpp"
#include "sim/safety_filter.hpp"
#include "sim/autopilot.hpp"
#include "sim/sng.hpp"

namespace uavform {

/// One UAV's identity and initial condition. Speed, inclination and heading
/// default to the cruise state (the paper starts every UAV in cruise).
struct UavSpec {
  std::string id;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  std::optional<double> speed_mps;
  std::optional<double> gamma_rad;
  std::optional<double> psi_rad;
};

enum class AssignmentSolver { kAuto, kExhaustive, kPolynomial };

/// The SUNDIALS integrator of the closed loop (sim/ode_integrator.hpp).
enum class IntegratorKind {
  kCvode,   ///< CVODE Adams-Moulton with fixed-point iteration: restarts at order 1 (the default)
  kArkode,  ///< ARKODE ERKStep, Bogacki-Shampine 3(2): one-step, so restarts cost no order
};
const char* ToString(IntegratorKind k);  ///< "cvode" or "arkode", as in scene files

/// Where Algorithm 1 starts at each control sample.
enum class Chi0Start {
  kFixed,     ///< from SngSettings::chi0 every time, as the paper prescribes (the default)
  kPrevious,  ///< from the previous sample's converged costates (the first from SngSettings::chi0)
};

const char* ToString(Chi0Start c);  ///< "fixed" or "previous"

struct Scenario {
  std::string name = "unnamed";
  std::string description;
  std::string source;  ///< where the scene came from (file path, or a built-in's name)

  // [simulation]
  double t_end_s = 60.0;
  double control_rate_hz = 50.0;  ///< Algorithm 1 sampling (zero-order hold)
  double output_rate_hz = 50.0;   ///< trajectory.csv / w.csv sampling
  double rtol = 1e-6;             ///< relative tolerance of the integrator
  IntegratorKind integrator = IntegratorKind::kCvode;
  double v_min_mps = 10.0;        ///< envelope: the run stops below this airspeed
  double gamma_max_rad = 1.3962634015954636;  ///< envelope: |gamma| limit, 80 deg

  // [airframe], [flight]
  Airframe airframe;
  double altitude_m = 500.0;  ///< ISA density is taken here and held constant; the frozen turbulence field's height
  double gravity_mps2 = 9.80665;
  Eigen::Vector3d cruise_velocity_mps{30.45, 0.0, 0.0};  ///< baseline motion over the ground, level (Table 2)
  Eigen::Vector3d relative_origin_m{500.0, 0.0, 0.0};    ///< relative-motion frame origin at t = 0 (Table 2)

  // [game]
  GameWeights weights;
  double weight_scale = 1.0;  ///< multiplies every Q (notes on scale)
  SngSettings sng;
  Chi0Start chi0_start = Chi0Start::kFixed;  ///< scene key game.chi0 = "previous" selects kPrevious
  double converged_w_m2 = 1.0;  ///< varsigma_2

  // [limiter], [autopilot]
  VelocityLimiter limiter;
  AutopilotGains gains;
  InputLimits limits;
  ActuatorLag lag;

  // [wind], [turbulence], [[gust]]: calm air unless given
  AtmosphereSpec atmosphere;

  // [safety], [controller]: no filter and the paper's game unless given
  SafetySpec safety;
  ControllerSpec controller;

  // [assignment], [formation], [[uav]]
  AssignmentSolver solver = AssignmentSolver::kAuto;
  std::optional<std::string> pinned_leader;
  std::map<std::string, int> pinned_slots;  ///< uav id -> slot index (0-based)
  std::vector<Eigen::Vector3d> slots_m;     ///< d_i, offset of slot i from the leader
  std::vector<UavSpec> uavs;

  Environment environment() const;
  GameWeights scaled_weights() const;  ///< weights with Q multiplied by weight_scale
};

}  // namespace uavform
