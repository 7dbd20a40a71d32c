#pragma once
/// @file sundials_problem.hpp
/// What uavform's CVODE and ARKODE integrators share (sim/cvode_integrator.*,
/// sim/arkode_integrator.*): the SUNDIALS context and the serial state vector
/// with uavform's compiled kernels (sim/cvode_vector_ops.hpp), one owner for
/// each; the right-hand side y' = f(t, y) called through SUNDIALS' C
/// callback, an exception from it kept for the caller; and the library's
/// error messages, joined to every failure an integrator reports.
/// Internal to the two integrators.

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <exception>
#include <memory>
#include <span>
#include <string>
#include <type_traits>

#include "sim/ode_integrator.hpp"

namespace uavform::detail {

struct SundialsProblem {
  struct ContextDeleter {
    void operator()(SUNContext c) const { SUNContext_Free(&c); }
  };
  struct VectorDeleter {
    void operator()(_generic_N_Vector* v) const { N_VDestroy(v); }
  };
  using VectorPtr = std::unique_ptr<_generic_N_Vector, VectorDeleter>;

  // A class that derives from this one destroys its own SUNDIALS objects
  // (the integrator memory, solvers) before these, the context last.
  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter> ctx;
  VectorPtr y;
  VectorPtr abstol;  ///< per-component absolute tolerances, when given
  OdeIntegrator::Rhs rhs;
  int n = 0;
  std::exception_ptr rhs_error;  ///< what the right-hand side threw
  std::string message;           ///< the library's last error message
  const char* who = "";          ///< the integrator, for messages
  std::string (*flag_name)(int) = nullptr;

  /// Checks n against y0, makes the context and y = y0 (with the compiled
  /// kernels, which every vector the library clones from y inherits).
  void Start(const char* who_name, std::string (*flag_name_of)(int), int size, OdeIntegrator::Rhs f,
             std::span<const double> y0);
  /// abstol from one value per state (throws std::invalid_argument otherwise).
  void MakeAbsTol(std::span<const double> abs_tol);
  /// Throws IntegratorError "WHO: CALL failed with FLAG (message)" for a
  /// negative flag.
  void Check(int flag, const char* call) const;

  /// The right-hand side as SUNDIALS calls it; user_data is this object.
  static int RhsAdapter(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data);
  /// The library's error handler; data is this object.
  static void ErrorHandler(int, const char* module, const char* function, char* msg, void* data);
  /// This object as the user data of the callbacks above.
  void* user_data() { return this; }
};

}  // namespace uavform::detail
