// uavform's serial N_Vector kernels (sim/cvode_vector_ops.hpp) against
// SUNDIALS' own serial kernels, which serve as the independent computation:
// each test builds the same inputs in a vector with SUNDIALS' operations
// (fused operations enabled) and in one with ours, applies the operation
// through the generic N_V* call, and compares.

#include "sim/cvode_vector_ops.hpp"

#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

namespace uavform {
namespace {

class VectorOpsTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(SUNContext_Create(nullptr, &ctx_), 0); }
  void TearDown() override {
    for (N_Vector v : owned_) N_VDestroy(v);
    SUNContext_Free(&ctx_);
  }

  // A pair of vectors of length n with the same random entries: [0] uses
  // SUNDIALS' kernels, [1] uavform's.
  std::array<N_Vector, 2> Pair(int n, double lo = -3.0, double hi = 3.0) {
    std::uniform_real_distribution<double> u(lo, hi);
    std::array<N_Vector, 2> p{N_VNew_Serial(n, ctx_), N_VNew_Serial(n, ctx_)};
    N_VEnableFusedOps_Serial(p[0], SUNTRUE);
    InstallFastSerialOps(p[1]);
    for (int i = 0; i < n; ++i) NV_Ith_S(p[0], i) = NV_Ith_S(p[1], i) = u(rng_);
    owned_.push_back(p[0]);
    owned_.push_back(p[1]);
    return p;
  }

  static void ExpectSame(N_Vector ref, N_Vector ours, double tol = 1e-15) {
    ASSERT_EQ(NV_LENGTH_S(ref), NV_LENGTH_S(ours));
    for (sunindextype i = 0; i < NV_LENGTH_S(ref); ++i) {
      const double r = NV_Ith_S(ref, i), o = NV_Ith_S(ours, i);
      EXPECT_NEAR(o, r, tol * (1.0 + std::abs(r))) << "entry " << i;
    }
  }

  SUNContext ctx_ = nullptr;
  std::vector<N_Vector> owned_;
  std::mt19937 rng_{20250611};
};

// Lengths around the four-way unrolling of the reductions, and the paper
// scenario's 63 states.
const int kLengths[] = {1, 3, 4, 5, 9, 63, 64, 257};

TEST_F(VectorOpsTest, ElementwiseOperationsMatchSundials) {
  for (int n : kLengths) {
    SCOPED_TRACE(n);
    auto x = Pair(n), y = Pair(n), z = Pair(n), nz = Pair(n, 0.5, 2.0);
    const std::vector<std::function<void(int)>> ops = {
        [&](int k) { N_VLinearSum(0.7, x[k], -1.3, y[k], z[k]); },
        [&](int k) { N_VLinearSum(1.0, x[k], 1.0, y[k], y[k]); },  // in place, SUNDIALS' special case
        [&](int k) { N_VLinearSum(-1.0, x[k], 2.0, y[k], x[k]); },
        [&](int k) { N_VConst(4.25, z[k]); },
        [&](int k) { N_VProd(x[k], y[k], z[k]); },
        [&](int k) { N_VDiv(x[k], nz[k], z[k]); },
        [&](int k) { N_VScale(-2.5, x[k], z[k]); },
        [&](int k) { N_VScale(3.0, z[k], z[k]); },
        [&](int k) { N_VAbs(x[k], z[k]); },
        [&](int k) { N_VInv(nz[k], z[k]); },
        [&](int k) { N_VAddConst(x[k], -0.125, z[k]); },
        [&](int k) { N_VCompare(1.5, x[k], z[k]); },
    };
    for (size_t op = 0; op < ops.size(); ++op) {
      SCOPED_TRACE(op);
      ops[op](0);
      ops[op](1);
      ExpectSame(x[0], x[1]);
      ExpectSame(y[0], y[1]);
      ExpectSame(z[0], z[1]);
    }
  }
}

TEST_F(VectorOpsTest, ReductionsMatchSundials) {
  for (int n : kLengths) {
    SCOPED_TRACE(n);
    auto x = Pair(n), w = Pair(n, 0.0, 1e6), id = Pair(n, -1.0, 1.0), y = Pair(n);
    const auto rel = [](double r) { return 1e-14 * (1.0 + std::abs(r)); };
    // The dot product of mixed signs may cancel: bound its rounding by n eps sum |x_i y_i|.
    EXPECT_NEAR(N_VDotProd(x[1], y[1]), N_VDotProd(x[0], y[0]), 9.0 * n * 1e-15);
    EXPECT_EQ(N_VMaxNorm(x[1]), N_VMaxNorm(x[0]));
    EXPECT_NEAR(N_VWrmsNorm(x[1], w[1]), N_VWrmsNorm(x[0], w[0]), rel(N_VWrmsNorm(x[0], w[0])));
    EXPECT_NEAR(N_VWrmsNormMask(x[1], w[1], id[1]), N_VWrmsNormMask(x[0], w[0], id[0]),
                rel(N_VWrmsNormMask(x[0], w[0], id[0])));
    EXPECT_EQ(N_VMin(x[1]), N_VMin(x[0]));
    EXPECT_NEAR(N_VWL2Norm(x[1], w[1]), N_VWL2Norm(x[0], w[0]), rel(N_VWL2Norm(x[0], w[0])));
    EXPECT_NEAR(N_VL1Norm(x[1]), N_VL1Norm(x[0]), rel(N_VL1Norm(x[0])));
    EXPECT_NEAR(N_VWSqrSumLocal(x[1], w[1]), N_VWSqrSumLocal(x[0], w[0]), rel(N_VWSqrSumLocal(x[0], w[0])));
    EXPECT_NEAR(N_VWSqrSumMaskLocal(x[1], w[1], id[1]), N_VWSqrSumMaskLocal(x[0], w[0], id[0]),
                rel(N_VWSqrSumMaskLocal(x[0], w[0], id[0])));
  }
}

TEST_F(VectorOpsTest, WeightedNormIsTheHandComputedValue) {
  // 5 entries: x = (1, 2, 3, 4, 5), w = (1, 0.5, 1/3, 0.25, 0.2): every
  // x_i w_i = 1, so the WRMS norm is 1 and the weighted L2 norm sqrt(5).
  auto x = Pair(5), w = Pair(5);
  for (int i = 0; i < 5; ++i) {
    NV_Ith_S(x[1], i) = i + 1.0;
    NV_Ith_S(w[1], i) = 1.0 / (i + 1.0);
  }
  EXPECT_NEAR(N_VWrmsNorm(x[1], w[1]), 1.0, 1e-15);
  EXPECT_NEAR(N_VWL2Norm(x[1], w[1]), std::sqrt(5.0), 1e-15);
}

TEST_F(VectorOpsTest, InvTestSkipsZerosAndReportsThem) {
  auto x = Pair(6, 1.0, 2.0), z = Pair(6);
  EXPECT_TRUE(N_VInvTest(x[0], z[0]));
  EXPECT_TRUE(N_VInvTest(x[1], z[1]));
  ExpectSame(z[0], z[1]);
  NV_Ith_S(x[0], 2) = NV_Ith_S(x[1], 2) = 0.0;
  NV_Ith_S(z[0], 2) = NV_Ith_S(z[1], 2) = 7.0;
  EXPECT_FALSE(N_VInvTest(x[0], z[0]));
  EXPECT_FALSE(N_VInvTest(x[1], z[1]));
  ExpectSame(z[0], z[1]);
  EXPECT_EQ(NV_Ith_S(z[1], 2), 7.0);
}

TEST_F(VectorOpsTest, FusedOperationsMatchSundialsIncludingInPlace) {
  for (int n : kLengths) {
    SCOPED_TRACE(n);
    for (int nvec : {1, 2, 3, 5, 6, 9}) {
      SCOPED_TRACE(nvec);
      std::vector<std::array<N_Vector, 2>> X, Y, Z;
      for (int k = 0; k < nvec; ++k) {
        X.push_back(Pair(n));
        Y.push_back(Pair(n));
        Z.push_back(Pair(n));
      }
      std::vector<double> c(nvec);
      for (int k = 0; k < nvec; ++k) c[k] = 0.5 - 0.3 * k;
      auto column = [&](std::vector<std::array<N_Vector, 2>>& V, int s) {
        std::vector<N_Vector> out;
        for (auto& p : V) out.push_back(p[s]);
        return out;
      };
      for (int s = 0; s < 2; ++s) {
        std::vector<N_Vector> xs = column(X, s), ys = column(Y, s), zs = column(Z, s);
        ASSERT_EQ(N_VLinearCombination(nvec, c.data(), xs.data(), zs[0]), 0);
        // In place: the result overwrites the first input, as CVODE's Nordsieck updates do.
        ASSERT_EQ(N_VLinearCombination(nvec, c.data(), ys.data(), ys[0]), 0);
        ASSERT_EQ(N_VScaleAddMulti(nvec, c.data(), xs[0], ys.data(), zs.data()), 0);
        ASSERT_EQ(N_VScaleVectorArray(nvec, c.data(), xs.data(), xs.data()), 0);
        ASSERT_EQ(N_VLinearSumVectorArray(nvec, 0.25, xs.data(), -0.75, ys.data(), ys.data()), 0);
        std::vector<double> norms(nvec), dots(nvec);
        std::vector<N_Vector> ws = column(Z, s);
        ASSERT_EQ(N_VWrmsNormVectorArray(nvec, xs.data(), ws.data(), norms.data()), 0);
        ASSERT_EQ(N_VDotProdMulti(nvec, xs[0], ys.data(), dots.data()), 0);
        for (int k = 0; k < nvec; ++k) {
          NV_Ith_S(zs[k], 0) += norms[k] + dots[k];  // fold the reductions into the compared data
        }
      }
      for (int k = 0; k < nvec; ++k) {
        ExpectSame(X[k][0], X[k][1], 1e-14);
        ExpectSame(Y[k][0], Y[k][1], 1e-14);
        ExpectSame(Z[k][0], Z[k][1], 1e-13);
      }
    }
  }
}

TEST_F(VectorOpsTest, LinearCombinationMayOverwriteAnyInput) {
  // z = 2 a + 3 b - c written into c, with a = (1, 2), b = (10, 20),
  // c = (100, 200): (2 + 30 - 100, 4 + 60 - 200) = (-68, -136).
  auto a = Pair(2), b = Pair(2), c = Pair(2);
  const double va[] = {1, 2}, vb[] = {10, 20}, vc[] = {100, 200};
  for (int i = 0; i < 2; ++i) {
    NV_Ith_S(a[1], i) = va[i];
    NV_Ith_S(b[1], i) = vb[i];
    NV_Ith_S(c[1], i) = vc[i];
  }
  double coef[] = {2, 3, -1};
  N_Vector X[] = {a[1], b[1], c[1]};
  ASSERT_EQ(N_VLinearCombination(3, coef, X, c[1]), 0);
  EXPECT_EQ(NV_Ith_S(c[1], 0), -68.0);
  EXPECT_EQ(NV_Ith_S(c[1], 1), -136.0);
}

TEST_F(VectorOpsTest, ClonesInheritTheKernels) {
  auto x = Pair(4);
  N_Vector clone = N_VClone(x[1]);
  ASSERT_NE(clone, nullptr);
  EXPECT_EQ(clone->ops->nvwrmsnorm, x[1]->ops->nvwrmsnorm);
  EXPECT_NE(clone->ops->nvwrmsnorm, x[0]->ops->nvwrmsnorm);
  N_VDestroy(clone);
}

TEST_F(VectorOpsTest, RejectsNullVector) { EXPECT_THROW(InstallFastSerialOps(nullptr), std::invalid_argument); }

}  // namespace
}  // namespace uavform
