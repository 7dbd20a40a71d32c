#include "sim/cvode_vector_ops.hpp"

#include <nvector/nvector_serial.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace uavform {
namespace {

using Real = sunrealtype;
using Index = sunindextype;

inline Index Len(N_Vector v) { return NV_LENGTH_S(v); }
inline Real* Data(N_Vector v) { return NV_DATA_S(v); }

// --- standard operations ----------------------------------------------------

void LinearSum(Real a, N_Vector x, Real b, N_Vector y, N_Vector z) {  // z = a x + b y
  const Index n = Len(x);
  const Real* xd = Data(x);
  const Real* yd = Data(y);
  Real* zd = Data(z);
  for (Index i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}

void Const(Real c, N_Vector z) { std::fill_n(Data(z), Len(z), c); }

void Prod(N_Vector x, N_Vector y, N_Vector z) {
  const Index n = Len(x);
  const Real *xd = Data(x), *yd = Data(y);
  Real* zd = Data(z);
  for (Index i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}

void Div(N_Vector x, N_Vector y, N_Vector z) {
  const Index n = Len(x);
  const Real *xd = Data(x), *yd = Data(y);
  Real* zd = Data(z);
  for (Index i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
}

void Scale(Real c, N_Vector x, N_Vector z) {
  const Index n = Len(x);
  const Real* xd = Data(x);
  Real* zd = Data(z);
  for (Index i = 0; i < n; ++i) zd[i] = c * xd[i];
}

void Abs(N_Vector x, N_Vector z) {
  const Index n = Len(x);
  const Real* xd = Data(x);
  Real* zd = Data(z);
  for (Index i = 0; i < n; ++i) zd[i] = std::abs(xd[i]);
}

void Inv(N_Vector x, N_Vector z) {
  const Index n = Len(x);
  const Real* xd = Data(x);
  Real* zd = Data(z);
  for (Index i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}

void AddConst(N_Vector x, Real b, N_Vector z) {
  const Index n = Len(x);
  const Real* xd = Data(x);
  Real* zd = Data(z);
  for (Index i = 0; i < n; ++i) zd[i] = xd[i] + b;
}

// Sum of term(i) over i < n in four partial sums, which lets the compiler
// keep four independent additions in flight.
template <class Term>
Real Sum4(Index n, Term term) {
  Real s[4] = {0, 0, 0, 0};
  Index i = 0;
  for (; i + 4 <= n; i += 4) {
    for (int k = 0; k < 4; ++k) s[k] += term(i + k);
  }
  for (; i < n; ++i) s[0] += term(i);
  return (s[0] + s[1]) + (s[2] + s[3]);
}

Real DotProd(N_Vector x, N_Vector y) {
  const Real *xd = Data(x), *yd = Data(y);
  return Sum4(Len(x), [&](Index i) { return xd[i] * yd[i]; });
}

Real MaxNorm(N_Vector x) {
  const Index n = Len(x);
  const Real* xd = Data(x);
  Real m = 0;
  for (Index i = 0; i < n; ++i) m = std::max(m, std::abs(xd[i]));
  return m;
}

// Sum of (x_i w_i)^2, optionally over the entries with id_i > 0.
Real WSqrSum(N_Vector x, N_Vector w) {
  const Real *xd = Data(x), *wd = Data(w);
  return Sum4(Len(x), [&](Index i) {
    const Real p = xd[i] * wd[i];
    return p * p;
  });
}

Real WSqrSumMask(N_Vector x, N_Vector w, N_Vector id) {
  const Index n = Len(x);
  const Real *xd = Data(x), *wd = Data(w), *idd = Data(id);
  Real s = 0;
  for (Index i = 0; i < n; ++i) {
    if (idd[i] > 0) {
      const Real p = xd[i] * wd[i];
      s += p * p;
    }
  }
  return s;
}

Real WrmsNorm(N_Vector x, N_Vector w) { return std::sqrt(WSqrSum(x, w) / static_cast<Real>(Len(x))); }

Real WrmsNormMask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(WSqrSumMask(x, w, id) / static_cast<Real>(Len(x)));
}

Real Min(N_Vector x) {
  const Index n = Len(x);
  const Real* xd = Data(x);
  Real m = xd[0];
  for (Index i = 1; i < n; ++i) m = std::min(m, xd[i]);
  return m;
}

Real WL2Norm(N_Vector x, N_Vector w) { return std::sqrt(WSqrSum(x, w)); }

Real L1Norm(N_Vector x) {
  const Index n = Len(x);
  const Real* xd = Data(x);
  Real s = 0;
  for (Index i = 0; i < n; ++i) s += std::abs(xd[i]);
  return s;
}

void Compare(Real c, N_Vector x, N_Vector z) {  // z_i = 1 if |x_i| >= c else 0
  const Index n = Len(x);
  const Real* xd = Data(x);
  Real* zd = Data(z);
  for (Index i = 0; i < n; ++i) zd[i] = std::abs(xd[i]) >= c ? 1.0 : 0.0;
}

sunbooleantype InvTest(N_Vector x, N_Vector z) {  // z = 1/x where x_i != 0; false if any x_i == 0
  const Index n = Len(x);
  const Real* xd = Data(x);
  Real* zd = Data(z);
  bool ok = true;
  for (Index i = 0; i < n; ++i) {
    if (xd[i] == 0.0) {
      ok = false;
    } else {
      zd[i] = 1.0 / xd[i];
    }
  }
  return ok ? SUNTRUE : SUNFALSE;
}

// --- fused and vector-array operations ----------------------------------------

// z_i = sum_k c_k x_k,i for K inputs known at compile time, in one pass: every
// input element is read before z_i is written, so z may be any input.
template <int K>
void Combine(const Real* c, const Real* const* x, Index n, Real* z) {
  for (Index i = 0; i < n; ++i) {
    Real acc = c[0] * x[0][i];
    for (int k = 1; k < K; ++k) acc += c[k] * x[k][i];
    z[i] = acc;
  }
}

int LinearCombination(int nvec, Real* c, N_Vector* X, N_Vector z) {  // z = sum_k c_k X_k
  const Index n = Len(z);
  Real* zd = Data(z);
  if (nvec == 1) {
    Scale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    LinearSum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  // The sum starts from the input that is z, if one is (SUNDIALS' own
  // kernel does the same), then adds the others in order; each element is
  // summed in that order whatever the path below.
  int first = 0;
  for (int k = 0; k < nvec; ++k) {
    if (X[k] == z) first = k;
  }
  constexpr int kMaxFused = 8;
  if (nvec <= kMaxFused) {
    // ERKStep combines up to stages + 1 vectors per stage and per solution;
    // one pass instead of one per vector.
    Real cs[kMaxFused];
    const Real* xs[kMaxFused];
    cs[0] = c[first];
    xs[0] = Data(X[first]);
    for (int k = 0, m = 1; k < nvec; ++k) {
      if (k == first) continue;
      cs[m] = c[k];
      xs[m++] = Data(X[k]);
    }
    switch (nvec) {
      case 3: Combine<3>(cs, xs, n, zd); return 0;
      case 4: Combine<4>(cs, xs, n, zd); return 0;
      case 5: Combine<5>(cs, xs, n, zd); return 0;
      case 6: Combine<6>(cs, xs, n, zd); return 0;
      case 7: Combine<7>(cs, xs, n, zd); return 0;
      case 8: Combine<8>(cs, xs, n, zd); return 0;
    }
  }
  // Column by column keeps the inner loop contiguous. Where z is one of the
  // inputs, that input's column is used before z is overwritten.
  const Real* fd = Data(X[first]);
  for (Index i = 0; i < n; ++i) zd[i] = c[first] * fd[i];
  for (int k = 0; k < nvec; ++k) {
    if (k == first) continue;
    const Real* xd = Data(X[k]);
    const Real ck = c[k];
    for (Index i = 0; i < n; ++i) zd[i] += ck * xd[i];
  }
  return 0;
}

int ScaleAddMulti(int nvec, Real* a, N_Vector x, N_Vector* Y, N_Vector* Z) {  // Z_k = a_k x + Y_k
  const Index n = Len(x);
  const Real* xd = Data(x);
  for (int k = 0; k < nvec; ++k) {
    const Real* yd = Data(Y[k]);
    Real* zd = Data(Z[k]);
    const Real ak = a[k];
    for (Index i = 0; i < n; ++i) zd[i] = ak * xd[i] + yd[i];
  }
  return 0;
}

int DotProdMulti(int nvec, N_Vector x, N_Vector* Y, Real* dots) {
  for (int k = 0; k < nvec; ++k) dots[k] = DotProd(x, Y[k]);
  return 0;
}

int LinearSumVectorArray(int nvec, Real a, N_Vector* X, Real b, N_Vector* Y, N_Vector* Z) {
  for (int k = 0; k < nvec; ++k) LinearSum(a, X[k], b, Y[k], Z[k]);
  return 0;
}

int ScaleVectorArray(int nvec, Real* c, N_Vector* X, N_Vector* Z) {
  for (int k = 0; k < nvec; ++k) Scale(c[k], X[k], Z[k]);
  return 0;
}

int ConstVectorArray(int nvec, Real c, N_Vector* Z) {
  for (int k = 0; k < nvec; ++k) Const(c, Z[k]);
  return 0;
}

int WrmsNormVectorArray(int nvec, N_Vector* X, N_Vector* W, Real* norms) {
  for (int k = 0; k < nvec; ++k) norms[k] = WrmsNorm(X[k], W[k]);
  return 0;
}

int WrmsNormMaskVectorArray(int nvec, N_Vector* X, N_Vector* W, N_Vector id, Real* norms) {
  for (int k = 0; k < nvec; ++k) norms[k] = WrmsNormMask(X[k], W[k], id);
  return 0;
}

// Z[j][k] = a_j X_k + Y[j][k]
int ScaleAddMultiVectorArray(int nvec, int nsum, Real* a, N_Vector* X, N_Vector** Y, N_Vector** Z) {
  for (int k = 0; k < nvec; ++k) {
    for (int j = 0; j < nsum; ++j) {
      const Index n = Len(X[k]);
      const Real *xd = Data(X[k]), *yd = Data(Y[j][k]);
      Real* zd = Data(Z[j][k]);
      for (Index i = 0; i < n; ++i) zd[i] = a[j] * xd[i] + yd[i];
    }
  }
  return 0;
}

// Z_k = sum_j c_j X[j][k]
int LinearCombinationVectorArray(int nvec, int nsum, Real* c, N_Vector** X, N_Vector* Z) {
  std::vector<N_Vector> column(static_cast<size_t>(nsum));  // only CVODES' sensitivities call this
  for (int k = 0; k < nvec; ++k) {
    for (int j = 0; j < nsum; ++j) column[j] = X[j][k];
    LinearCombination(nsum, c, column.data(), Z[k]);
  }
  return 0;
}

}  // namespace

void InstallFastSerialOps(N_Vector v) {
  if (v == nullptr || v->ops == nullptr || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL) {
    throw std::invalid_argument("InstallFastSerialOps(): expected a serial N_Vector made by N_VNew_Serial");
  }
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = LinearSum;
  o->nvconst = Const;
  o->nvprod = Prod;
  o->nvdiv = Div;
  o->nvscale = Scale;
  o->nvabs = Abs;
  o->nvinv = Inv;
  o->nvaddconst = AddConst;
  o->nvdotprod = DotProd;
  o->nvmaxnorm = MaxNorm;
  o->nvwrmsnorm = WrmsNorm;
  o->nvwrmsnormmask = WrmsNormMask;
  o->nvmin = Min;
  o->nvwl2norm = WL2Norm;
  o->nvl1norm = L1Norm;
  o->nvcompare = Compare;
  o->nvinvtest = InvTest;
  // Local reductions (the same as the global ones for a serial vector).
  o->nvdotprodlocal = DotProd;
  o->nvmaxnormlocal = MaxNorm;
  o->nvminlocal = Min;
  o->nvl1normlocal = L1Norm;
  o->nvinvtestlocal = InvTest;
  o->nvwsqrsumlocal = WSqrSum;
  o->nvwsqrsummasklocal = WSqrSumMask;
  // Fused and vector-array operations.
  o->nvlinearcombination = LinearCombination;
  o->nvscaleaddmulti = ScaleAddMulti;
  o->nvdotprodmulti = DotProdMulti;
  o->nvlinearsumvectorarray = LinearSumVectorArray;
  o->nvscalevectorarray = ScaleVectorArray;
  o->nvconstvectorarray = ConstVectorArray;
  o->nvwrmsnormvectorarray = WrmsNormVectorArray;
  o->nvwrmsnormmaskvectorarray = WrmsNormMaskVectorArray;
  o->nvscaleaddmultivectorarray = ScaleAddMultiVectorArray;
  o->nvlinearcombinationvectorarray = LinearCombinationVectorArray;
}

}  // namespace uavform
