#include "sim/sundials_problem.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "sim/cvode_vector_ops.hpp"

namespace uavform::detail {

void SundialsProblem::Start(const char* who_name, std::string (*flag_name_of)(int), int size, OdeIntegrator::Rhs f,
                            std::span<const double> y0) {
  who = who_name;
  flag_name = flag_name_of;
  n = size;
  rhs = std::move(f);
  if (n <= 0 || static_cast<int>(y0.size()) != n) {
    throw std::invalid_argument(std::string(who) + ": state size must be positive and match y0");
  }
  SUNContext c = nullptr;
  if (SUNContext_Create(nullptr, &c) != 0) throw IntegratorError(std::string(who) + ": SUNContext_Create failed");
  ctx.reset(c);
  y.reset(N_VNew_Serial(n, c));
  if (!y) throw IntegratorError(std::string(who) + ": N_VNew_Serial failed");
  InstallFastSerialOps(y.get());
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(y.get()));
}

void SundialsProblem::MakeAbsTol(std::span<const double> abs_tol) {
  if (static_cast<int>(abs_tol.size()) != n) {
    throw std::invalid_argument(std::string(who) + ": abs_tol must have one entry per state");
  }
  abstol.reset(N_VNew_Serial(n, ctx.get()));
  if (!abstol) throw IntegratorError(std::string(who) + ": N_VNew_Serial failed");
  InstallFastSerialOps(abstol.get());
  std::copy(abs_tol.begin(), abs_tol.end(), N_VGetArrayPointer(abstol.get()));
}

void SundialsProblem::Check(int flag, const char* call) const {
  if (flag < 0) {
    std::ostringstream s;
    s << who << ": " << call << " failed with " << (flag_name ? flag_name(flag) : std::to_string(flag));
    if (!message.empty()) s << " (" << message << ")";
    throw IntegratorError(s.str());
  }
}

int SundialsProblem::RhsAdapter(sunrealtype t, N_Vector yv, N_Vector ydot, void* user_data) {
  auto* self = static_cast<SundialsProblem*>(user_data);
  try {
    self->rhs(t, std::span<const double>(N_VGetArrayPointer(yv), self->n), std::span<double>(N_VGetArrayPointer(ydot), self->n));
    return 0;
  } catch (...) {
    self->rhs_error = std::current_exception();
    return -1;  // unrecoverable
  }
}

void SundialsProblem::ErrorHandler(int, const char* module, const char* function, char* msg, void* data) {
  auto* self = static_cast<SundialsProblem*>(data);
  self->message = std::string(module) + "::" + function + ": " + msg;
}

}  // namespace uavform::detail
