#pragma once
/// @file ode_integrator.hpp
/// What the closed loop needs from a SUNDIALS integrator: integrate
/// y' = f(t, y) to a stop time, restart after a discontinuity of f, and count
/// the work. Two implementations: CVODE (sim/cvode_integrator.hpp) and
/// ARKODE's explicit Runge-Kutta stepper (sim/arkode_integrator.hpp).

#include <functional>
#include <span>
#include <stdexcept>

namespace uavform {

/// Thrown when the integrator fails; what() carries the function, the return
/// flag name and the library's own message.
class IntegratorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class OdeIntegrator {
 public:
  /// ydot = f(t, y). It may throw; the exception is stored, the integrator is
  /// told the evaluation failed unrecoverably, and AdvanceTo() rethrows it.
  using Rhs = std::function<void(double t, std::span<const double> y, std::span<double> ydot)>;

  virtual ~OdeIntegrator() = default;

  /// Restarts at (t0, y0) after a discontinuity of the right-hand side.
  virtual void Reset(double t0, std::span<const double> y0) = 0;

  /// Integrates to t_stop exactly (the stop time is never stepped over) and
  /// writes y(t_stop).
  virtual void AdvanceTo(double t_stop, std::span<double> y) = 0;

  /// Accepted steps and right-hand-side evaluations since construction
  /// (restarts do not zero them).
  virtual long num_steps() const = 0;
  virtual long num_rhs_evals() const = 0;
};

}  // namespace uavform
