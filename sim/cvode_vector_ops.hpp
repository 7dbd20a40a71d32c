#pragma once
/// @file cvode_vector_ops.hpp
/// Optimised kernels for SUNDIALS' serial N_Vector, installed into a
/// vector's operation table.
///
/// Why: the serial N_Vector kernels of Debian 12's SUNDIALS 6.4.1 are built
/// without optimisation (every loop keeps its accumulator on the stack; see
/// `objdump -d` of N_VWSqrSumLocal_Serial in libsundials_cvode.so.6.4.1). On
/// the paper scenario they took about 40 % of the closed loop's time, a
/// quarter in the weighted root-mean-square norm alone. SUNDIALS lets a user
/// supply the vector operations (the N_Vector_Ops table is public API, and
/// N_VClone copies it to every vector CVODE makes from ours), so uavform
/// keeps SUNDIALS' serial vector layout and its constructors and replaces the
/// arithmetic with the loops below, compiled with the project's flags.
///
/// Every kernel computes what SUNDIALS documents for it (SUNDIALS
/// documentation, "Description of the NVECTOR operations"), element by
/// element with each element read before it is written, so z may alias any
/// input. Reductions use four partial sums, so their results may differ from
/// SUNDIALS' sequential sums in the last bits (tests/sim/cvode_vector_ops_test
/// compares every kernel with SUNDIALS' own).
///
/// The fused and vector-array operations (N_VLinearCombination,
/// N_VScaleAddMulti, ...) are installed as well, which lets CVODE do its
/// Nordsieck-history updates in one pass instead of one N_VLinearSum per
/// column.

struct _generic_N_Vector;

namespace uavform {

/// Replaces the arithmetic operations of a serial N_Vector (made by
/// N_VNew_Serial) with uavform's kernels. Vectors cloned from it afterwards
/// inherit them. Throws std::invalid_argument for a null or non-serial vector.
void InstallFastSerialOps(_generic_N_Vector* v);

}  // namespace uavform
