#pragma once
/// @file arkode_integrator.hpp
/// Owner of one SUNDIALS ARKODE integrator with its explicit Runge-Kutta
/// stepper (ERKStep) and an embedded error estimate.
///
/// Why beside CVODE: a Runge-Kutta method is one-step, so a restart after a
/// discontinuity of the right-hand side (the closed loop restarts at every
/// control sample) costs one evaluation of f and no loss of order, where a
/// multistep method starts again at order 1 with small steps. The step size
/// that the error controller reached before the restart is kept as the
/// first step after it.
///
/// Call order inside: SUNContext -> N_Vector -> ERKStepCreate -> tolerances
/// -> ERKStepSetTableNum -> ERKStepSetUserData. Every return code is checked;
/// every handle is released in reverse order on any exit. The state vector
/// carries uavform's compiled kernels (sim/cvode_vector_ops.hpp).

#include <memory>
#include <span>

#include "sim/ode_integrator.hpp"

namespace uavform {

/// ARKODE's explicit Butcher tables (with embedded error estimates) that
/// uavform uses. "First same as last" (FSAL): the last stage of a step is the
/// first of the next, so a step costs one evaluation fewer than its stages,
/// except the first step after a restart.
enum class ErkTable {
  kBogackiShampine32,  ///< ARKODE_BOGACKI_SHAMPINE_4_2_3: 4 stages, FSAL, order 3 (2)
  kDormandPrince54,    ///< ARKODE_DORMAND_PRINCE_7_4_5: 7 stages, FSAL, order 5 (4)
};

struct ArkodeOptions {
  ErkTable table = ErkTable::kBogackiShampine32;
  double rtol = 1e-6;
  double atol = 1e-6;               ///< used where abs_tol is empty
  std::span<const double> abs_tol;  ///< optional per-component absolute tolerance
  long max_steps = 20000;           ///< per AdvanceTo call
  double max_step_s = 0;            ///< 0: no limit
};

class ArkodeIntegrator final : public OdeIntegrator {
 public:
  ArkodeIntegrator(int n, Rhs rhs, const ArkodeOptions& options, double t0, std::span<const double> y0);
  ~ArkodeIntegrator() override;
  ArkodeIntegrator(const ArkodeIntegrator&) = delete;
  ArkodeIntegrator& operator=(const ArkodeIntegrator&) = delete;

  /// ERKStepReset: the next step starts from the last step size.
  void Reset(double t0, std::span<const double> y0) override;
  void AdvanceTo(double t_stop, std::span<double> y) override;
  long num_steps() const override;
  long num_rhs_evals() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uavform
