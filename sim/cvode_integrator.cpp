#include "sim/cvode_integrator.hpp"

#include "sim/sundials_problem.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <sstream>

namespace uavform {
namespace {

struct MatrixDeleter {
  void operator()(_generic_SUNMatrix* m) const { SUNMatDestroy(m); }
};
struct LinSolDeleter {
  void operator()(_generic_SUNLinearSolver* s) const { SUNLinSolFree(s); }
};
struct NonlinSolDeleter {
  void operator()(_generic_SUNNonlinearSolver* s) const { SUNNonlinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

std::string FlagName(int flag) {
  // CVodeGetReturnFlagName() returns a malloc'd string the caller frees.
  char* name = CVodeGetReturnFlagName(flag);
  std::string s = name ? name : "unknown flag";
  std::free(name);
  return s;
}

}  // namespace

// The shared SUNDIALS objects are in the base, destroyed after these.
struct CvodeIntegrator::Impl : detail::SundialsProblem {
  std::unique_ptr<_generic_SUNMatrix, MatrixDeleter> A;
  std::unique_ptr<_generic_SUNLinearSolver, LinSolDeleter> LS;
  std::unique_ptr<_generic_SUNNonlinearSolver, NonlinSolDeleter> NLS;
  std::unique_ptr<void, CvodeDeleter> mem;
  long steps_before_reset = 0, rhs_before_reset = 0;  // CVodeReInit() zeroes CVODE's counters

  long Steps() const {
    long v = 0;
    CVodeGetNumSteps(mem.get(), &v);
    return v;
  }
  long RhsEvals() const {
    long v = 0;
    CVodeGetNumRhsEvals(mem.get(), &v);
    return v;
  }

};

CvodeIntegrator::CvodeIntegrator(int n, Rhs rhs, const CvodeOptions& options, double t0,
                                 std::span<const double> y0)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.Start("CvodeIntegrator", &FlagName, n, std::move(rhs), y0);
  SUNContext ctx = m.ctx.get();
  const bool bdf = options.method == CvodeMethod::kBdf;
  if (bdf) {
    const int bw = std::clamp(options.half_bandwidth, 0, n - 1);
    m.A.reset(SUNBandMatrix(n, bw, bw, ctx));
    if (!m.A) throw IntegratorError("CvodeIntegrator: SUNBandMatrix failed");
    m.LS.reset(SUNLinSol_Band(m.y.get(), m.A.get(), ctx));
    if (!m.LS) throw IntegratorError("CvodeIntegrator: SUNLinSol_Band failed");
  } else {
    m.NLS.reset(SUNNonlinSol_FixedPoint(m.y.get(), 0, ctx));
    if (!m.NLS) throw IntegratorError("CvodeIntegrator: SUNNonlinSol_FixedPoint failed");
  }
  m.mem.reset(CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx));
  if (!m.mem) throw IntegratorError("CvodeIntegrator: CVodeCreate failed");
  void* mem = m.mem.get();
  m.Check(CVodeSetErrHandlerFn(mem, &Impl::ErrorHandler, m.user_data()), "CVodeSetErrHandlerFn");
  m.Check(CVodeInit(mem, &Impl::RhsAdapter, t0, m.y.get()), "CVodeInit");
  if (!options.abs_tol.empty()) {
    m.MakeAbsTol(options.abs_tol);
    m.Check(CVodeSVtolerances(mem, options.rtol, m.abstol.get()), "CVodeSVtolerances");
  } else {
    m.Check(CVodeSStolerances(mem, options.rtol, options.atol), "CVodeSStolerances");
  }
  if (bdf) {
    m.Check(CVodeSetLinearSolver(mem, m.LS.get(), m.A.get()), "CVodeSetLinearSolver");
  } else {
    m.Check(CVodeSetNonlinearSolver(mem, m.NLS.get()), "CVodeSetNonlinearSolver");
  }
  m.Check(CVodeSetUserData(mem, m.user_data()), "CVodeSetUserData");
  m.Check(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
  if (options.max_step_s > 0) m.Check(CVodeSetMaxStep(mem, options.max_step_s), "CVodeSetMaxStep");
}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::Reset(double t0, std::span<const double> y0) {
  Impl& m = *impl_;
  // CVODE estimates the first step again. Starting from the last step size
  // instead was measured 4 % slower on the paper scenario (24 099 right-hand
  // sides in 40 s against 21 869), because the step before a stop time is
  // shortened to land on it and the next interval then starts too small or,
  // after a quiet interval, too large and fails its error test.
  m.steps_before_reset += m.Steps();
  m.rhs_before_reset += m.RhsEvals();
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(m.y.get()));
  m.Check(CVodeReInit(m.mem.get(), t0, m.y.get()), "CVodeReInit");
}

void CvodeIntegrator::AdvanceTo(double t_stop, std::span<double> y) {
  Impl& m = *impl_;
  m.rhs_error = nullptr;
  m.message.clear();
  m.Check(CVodeSetStopTime(m.mem.get(), t_stop), "CVodeSetStopTime");
  sunrealtype t_reached = 0;
  const int flag = CVode(m.mem.get(), t_stop, m.y.get(), &t_reached, CV_NORMAL);
  if (m.rhs_error) std::rethrow_exception(m.rhs_error);
  m.Check(flag, "CVode");
  const double* data = N_VGetArrayPointer(m.y.get());
  std::copy(data, data + m.n, y.begin());
}

long CvodeIntegrator::num_steps() const { return impl_->steps_before_reset + impl_->Steps(); }

long CvodeIntegrator::num_rhs_evals() const { return impl_->rhs_before_reset + impl_->RhsEvals(); }

}  // namespace uavform
