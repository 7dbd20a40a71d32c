#pragma once
/// @file cvode_integrator.hpp
/// Owner of one SUNDIALS CVODE integrator. Two methods:
///  - kAdams: Adams-Moulton with a fixed-point (functional) nonlinear solver,
///    for non-stiff problems; no Jacobian, no linear algebra.
///  - kBdf: BDF with Newton and a banded direct linear solver (difference-
///    quotient band Jacobian), for stiff problems.
/// SUNDIALS headers stay in the .cpp. The state vector is SUNDIALS' serial
/// N_Vector with uavform's compiled kernels in its operation table
/// (sim/cvode_vector_ops.hpp): Debian's serial kernels are unoptimised.
///
/// Call order inside (SUNDIALS examples, cv_kpr.cpp): SUNContext -> N_Vector
/// -> SUNBandMatrix -> SUNLinSol_Band -> CVodeCreate -> CVodeInit ->
/// tolerances -> CVodeSetLinearSolver -> CVodeSetUserData. Every return code
/// is checked; every handle is released in reverse order on any exit.

#include <memory>
#include <span>

#include "sim/ode_integrator.hpp"

namespace uavform {

enum class CvodeMethod { kAdams, kBdf };

struct CvodeOptions {
  CvodeMethod method = CvodeMethod::kAdams;
  double rtol = 1e-6;
  double atol = 1e-6;            ///< used where abs_tol is empty
  std::span<const double> abs_tol;  ///< optional per-component absolute tolerance
  int half_bandwidth = 0;        ///< kBdf: Jacobian half-bandwidth (mu = ml); n - 1 for dense
  long max_steps = 20000;        ///< per AdvanceTo call
  double max_step_s = 0;         ///< 0: no limit
};

class CvodeIntegrator final : public OdeIntegrator {
 public:
  CvodeIntegrator(int n, Rhs rhs, const CvodeOptions& options, double t0, std::span<const double> y0);
  ~CvodeIntegrator() override;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  /// Restarts at (t0, y0) after a discontinuity of the right-hand side
  /// (CVodeReInit: order 1, CVODE's own estimate of the first step).
  void Reset(double t0, std::span<const double> y0) override;

  /// Integrates to t_stop exactly (CVodeSetStopTime) and writes y(t_stop).
  void AdvanceTo(double t_stop, std::span<double> y) override;

  long num_steps() const override;
  long num_rhs_evals() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uavform
