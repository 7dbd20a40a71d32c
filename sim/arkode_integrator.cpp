#include "sim/arkode_integrator.hpp"

#include "sim/sundials_problem.hpp"

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <string>

namespace uavform {
namespace {

struct ErkStepDeleter {
  void operator()(void* mem) const { ERKStepFree(&mem); }
};

std::string FlagName(int flag) {
  // ERKStepGetReturnFlagName() returns a malloc'd string the caller frees.
  char* name = ERKStepGetReturnFlagName(flag);
  std::string s = name ? name : "unknown flag";
  std::free(name);
  return s;
}

ARKODE_ERKTableID TableId(ErkTable t) {
  switch (t) {
    case ErkTable::kBogackiShampine32: return ARKODE_BOGACKI_SHAMPINE_4_2_3;
    case ErkTable::kDormandPrince54: return ARKODE_DORMAND_PRINCE_7_4_5;
  }
  return ARKODE_DORMAND_PRINCE_7_4_5;
}

}  // namespace

// The shared SUNDIALS objects are in the base, destroyed after these.
struct ArkodeIntegrator::Impl : detail::SundialsProblem {
  std::unique_ptr<void, ErkStepDeleter> mem;
};

ArkodeIntegrator::ArkodeIntegrator(int n, Rhs rhs, const ArkodeOptions& options, double t0,
                                   std::span<const double> y0)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.Start("ArkodeIntegrator", &FlagName, n, std::move(rhs), y0);
  SUNContext ctx = m.ctx.get();
  m.mem.reset(ERKStepCreate(&Impl::RhsAdapter, t0, m.y.get(), ctx));
  if (!m.mem) throw IntegratorError("ArkodeIntegrator: ERKStepCreate failed");
  void* mem = m.mem.get();
  m.Check(ERKStepSetErrHandlerFn(mem, &Impl::ErrorHandler, m.user_data()), "ERKStepSetErrHandlerFn");
  if (!options.abs_tol.empty()) {
    m.MakeAbsTol(options.abs_tol);
    m.Check(ERKStepSVtolerances(mem, options.rtol, m.abstol.get()), "ERKStepSVtolerances");
  } else {
    m.Check(ERKStepSStolerances(mem, options.rtol, options.atol), "ERKStepSStolerances");
  }
  m.Check(ERKStepSetTableNum(mem, TableId(options.table)), "ERKStepSetTableNum");
  m.Check(ERKStepSetUserData(mem, m.user_data()), "ERKStepSetUserData");
  m.Check(ERKStepSetMaxNumSteps(mem, options.max_steps), "ERKStepSetMaxNumSteps");
  if (options.max_step_s > 0) m.Check(ERKStepSetMaxStep(mem, options.max_step_s), "ERKStepSetMaxStep");
}

ArkodeIntegrator::~ArkodeIntegrator() = default;

void ArkodeIntegrator::Reset(double t0, std::span<const double> y0) {
  Impl& m = *impl_;
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(m.y.get()));
  // ERKStep keeps the step size its controller chose last. Measured on the
  // paper scenario (60 s, rtol 1e-6, Bogacki-Shampine): 16 868 right-hand
  // sides; 33 318 when ARKODE estimates the first step again after every
  // restart, 18 275 when it first tries the whole 20 ms control interval.
  m.Check(ERKStepReset(m.mem.get(), t0, m.y.get()), "ERKStepReset");
}

void ArkodeIntegrator::AdvanceTo(double t_stop, std::span<double> y) {
  Impl& m = *impl_;
  m.rhs_error = nullptr;
  m.message.clear();
  m.Check(ERKStepSetStopTime(m.mem.get(), t_stop), "ERKStepSetStopTime");
  sunrealtype t_reached = 0;
  const int flag = ERKStepEvolve(m.mem.get(), t_stop, m.y.get(), &t_reached, ARK_NORMAL);
  if (m.rhs_error) std::rethrow_exception(m.rhs_error);
  m.Check(flag, "ERKStepEvolve");
  const double* data = N_VGetArrayPointer(m.y.get());
  std::copy(data, data + m.n, y.begin());
}

long ArkodeIntegrator::num_steps() const {
  long v = 0;
  ERKStepGetNumSteps(impl_->mem.get(), &v);
  return v;
}

long ArkodeIntegrator::num_rhs_evals() const {
  long v = 0;
  ERKStepGetNumRhsEvals(impl_->mem.get(), &v);
  return v;
}

}  // namespace uavform
