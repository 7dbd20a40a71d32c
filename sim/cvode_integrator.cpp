#include "sim/cvode_integrator.hpp"

#include "sim/cvode_vector_ops.hpp"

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

struct ContextDeleter {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorDeleter {
  void operator()(_generic_N_Vector* v) const { N_VDestroy(v); }
};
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

struct CvodeIntegrator::Impl {
  // Declared first so that it is destroyed last.
  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter> ctx;
  std::unique_ptr<_generic_N_Vector, VectorDeleter> y;
  std::unique_ptr<_generic_N_Vector, VectorDeleter> abstol;
  std::unique_ptr<_generic_SUNMatrix, MatrixDeleter> A;
  std::unique_ptr<_generic_SUNLinearSolver, LinSolDeleter> LS;
  std::unique_ptr<_generic_SUNNonlinearSolver, NonlinSolDeleter> NLS;
  std::unique_ptr<void, CvodeDeleter> mem;
  Rhs rhs;
  int n = 0;
  std::exception_ptr rhs_error;
  std::string cvode_message;  // last message from CVODE's error handler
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

  static int RhsAdapter(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    try {
      self->rhs(t, std::span<const double>(N_VGetArrayPointer(y), self->n),
                std::span<double>(N_VGetArrayPointer(ydot), self->n));
      return 0;
    } catch (...) {
      self->rhs_error = std::current_exception();
      return -1;  // unrecoverable
    }
  }

  static void ErrorHandler(int, const char* module, const char* function, char* msg, void* data) {
    auto* self = static_cast<Impl*>(data);
    self->cvode_message = std::string(module) + "::" + function + ": " + msg;
  }

  void Check(int flag, const char* call) const {
    if (flag < 0) {
      std::ostringstream s;
      s << "CvodeIntegrator: " << call << " failed with " << FlagName(flag);
      if (!cvode_message.empty()) s << " (" << cvode_message << ")";
      throw IntegratorError(s.str());
    }
  }
};

CvodeIntegrator::CvodeIntegrator(int n, Rhs rhs, const CvodeOptions& options, double t0,
                                 std::span<const double> y0)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.n = n;
  m.rhs = std::move(rhs);
  if (n <= 0 || static_cast<int>(y0.size()) != n) {
    throw std::invalid_argument("CvodeIntegrator: state size must be positive and match y0");
  }
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) throw IntegratorError("CvodeIntegrator: SUNContext_Create failed");
  m.ctx.reset(ctx);
  m.y.reset(N_VNew_Serial(n, ctx));
  if (!m.y) throw IntegratorError("CvodeIntegrator: N_VNew_Serial failed");
  InstallFastSerialOps(m.y.get());  // every vector CVODE clones from y inherits them
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(m.y.get()));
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
  m.Check(CVodeSetErrHandlerFn(mem, &Impl::ErrorHandler, &m), "CVodeSetErrHandlerFn");
  m.Check(CVodeInit(mem, &Impl::RhsAdapter, t0, m.y.get()), "CVodeInit");
  if (!options.abs_tol.empty()) {
    if (static_cast<int>(options.abs_tol.size()) != n) {
      throw std::invalid_argument("CvodeIntegrator: abs_tol must have one entry per state");
    }
    m.abstol.reset(N_VNew_Serial(n, ctx));
    if (!m.abstol) throw IntegratorError("CvodeIntegrator: N_VNew_Serial failed");
    InstallFastSerialOps(m.abstol.get());
    std::copy(options.abs_tol.begin(), options.abs_tol.end(), N_VGetArrayPointer(m.abstol.get()));
    m.Check(CVodeSVtolerances(mem, options.rtol, m.abstol.get()), "CVodeSVtolerances");
  } else {
    m.Check(CVodeSStolerances(mem, options.rtol, options.atol), "CVodeSStolerances");
  }
  if (bdf) {
    m.Check(CVodeSetLinearSolver(mem, m.LS.get(), m.A.get()), "CVodeSetLinearSolver");
  } else {
    m.Check(CVodeSetNonlinearSolver(mem, m.NLS.get()), "CVodeSetNonlinearSolver");
  }
  m.Check(CVodeSetUserData(mem, &m), "CVodeSetUserData");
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
  m.cvode_message.clear();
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
