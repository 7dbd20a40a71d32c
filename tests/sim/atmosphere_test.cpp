// sim/atmosphere.hpp against formulas written here, not against the code:
// the MIL-F-8785C check value, the shear law, the gust profile, the exact
// discretisation against Van Loan's matrix exponential, and the statistics
// of long streams (variance, autocorrelation, Welch spectrum) against the
// Dryden forms. Streams are seeded, so each statistic is one fixed sample.

#include "sim/atmosphere.hpp"

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <complex>
#include <vector>

namespace uavform {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A stream of n outputs (unit sigma) at steps of r = dt / tau.
std::vector<double> Stream(bool second_order, double r, size_t n, std::uint64_t seed = 7) {
  DrydenStream s(second_order, seed, 0, "test");
  std::vector<double> x(n);
  x[0] = s.value();
  for (size_t i = 1; i < n; ++i) x[i] = s.Step(r);
  return x;
}

double Mean(const std::vector<double>& x) {
  double m = 0;
  for (double v : x) m += v;
  return m / static_cast<double>(x.size());
}

// The autocovariance at lag k samples.
double Autocovariance(const std::vector<double>& x, size_t k) {
  const double m = Mean(x);
  double s = 0;
  for (size_t i = 0; i + k < x.size(); ++i) s += (x[i] - m) * (x[i + k] - m);
  return s / static_cast<double>(x.size() - k);
}

TEST(Atmosphere, DrydenScalesMatchTheMilSpecCheckValue) {
  // h = 100 m, W20 = 15 kt: L_u = 262.8 m, L_w = 100 m, sigma_u = 1.065 m/s, sigma_w = 0.772 m/s.
  const DrydenScales s = DrydenScalesAt(100.0, 15 * 1852.0 / 3600.0);
  EXPECT_NEAR(s.L_u_m, 262.8, 0.05);
  EXPECT_NEAR(s.L_v_m, 262.8, 0.05);
  EXPECT_NEAR(s.L_w_m, 100.0, 1e-9);
  EXPECT_NEAR(s.sigma_u_mps, 1.065, 0.0005);
  EXPECT_NEAR(s.sigma_w_mps, 0.772, 0.0005);
  // Above 2000 ft: L = 1750 ft and Fig. 7's moderate sigma at 3750 ft, 10.6 ft/s.
  const DrydenScales high = DrydenScalesAt(3750 * 0.3048, kW20Moderate_mps);
  EXPECT_NEAR(high.L_u_m, 1750 * 0.3048, 1e-9);
  EXPECT_NEAR(high.sigma_w_mps, 10.6 * 0.3048, 1e-12);
  // Continuous where the models meet: 1000 ft and 2000 ft.
  for (double h_ft : {1000.0, 2000.0}) {
    const DrydenScales a = DrydenScalesAt((h_ft - 1e-6) * 0.3048, kW20Severe_mps);
    const DrydenScales b = DrydenScalesAt((h_ft + 1e-6) * 0.3048, kW20Severe_mps);
    EXPECT_NEAR(a.L_u_m, b.L_u_m, 1e-3) << h_ft;
    EXPECT_NEAR(a.sigma_u_mps, b.sigma_u_mps, 1e-6) << h_ft;
    EXPECT_NEAR(a.sigma_w_mps, b.sigma_w_mps, 1e-6) << h_ft;
  }
}

TEST(Atmosphere, CalmAtTwentyFeetIsCalmAtEveryHeight) {
  // Fig. 7's light curve at 3750 ft is 7.4 ft/s (at W20 = 15 kt); below 15 kt
  // sigma is that times W20 / 15 kt, and 0.1 W20 below 1000 ft.
  const double h_m = 3750 * 0.3048;
  EXPECT_NEAR(DrydenScalesAt(h_m, kW20Light_mps).sigma_w_mps, 7.4 * 0.3048, 1e-12);
  EXPECT_NEAR(DrydenScalesAt(h_m, 0.5 * kW20Light_mps).sigma_w_mps, 0.5 * 7.4 * 0.3048, 1e-12);
  for (double height_m : {50.0, 500.0, h_m, 6000.0}) {
    const DrydenScales calm = DrydenScalesAt(height_m, 0.0);
    EXPECT_EQ(calm.sigma_u_mps, 0.0) << height_m;
    EXPECT_EQ(calm.sigma_v_mps, 0.0) << height_m;
    EXPECT_EQ(calm.sigma_w_mps, 0.0) << height_m;
  }
}

TEST(Atmosphere, LogShearGivesTheTwentyFootWindAtTwentyFeet) {
  WindSpec w;
  w.steady_mps = {0, 5, 0};
  w.shear = ShearModel::kLog;
  w.ground_altitude_m = 100;
  EXPECT_NEAR((MeanWind(w, 100 + 6.096) - w.steady_mps).norm(), 0.0, 1e-14);
  // u(h) = u20 ln(h / z0) / ln(6.096 / z0), held above 1000 ft.
  const double h = 200.0, expected = 5 * std::log(h / 0.6096) / std::log(6.096 / 0.6096);
  EXPECT_NEAR(MeanWind(w, 100 + h).y(), expected, 1e-12);
  EXPECT_EQ(MeanWind(w, 100 + 304.8), MeanWind(w, 100 + 2000));
  EXPECT_EQ(MeanWind(w, 100 + 0.1).norm(), 0.0);  // below z0: no wind
  // The gradient is the derivative of the law (central difference).
  const double dz = 1e-4;
  EXPECT_NEAR(MeanWindGradient(w, 100 + h).y(), (MeanWind(w, 100 + h + dz).y() - MeanWind(w, 100 + h - dz).y()) / (2 * dz), 1e-7);
  w.shear = ShearModel::kNone;
  EXPECT_EQ(MeanWind(w, 5000), w.steady_mps);
}

TEST(Atmosphere, AGustReachesItsAmplitudeAtItsLength) {
  EXPECT_EQ(GustProfile(-1, 120), 0.0);
  EXPECT_NEAR(GustProfile(60, 120), 0.5, 1e-15);
  EXPECT_EQ(GustProfile(120, 120), 1.0);
  EXPECT_EQ(GustProfile(500, 120), 1.0);
  // In a run: a UAV at the centroid with the cruise velocity enters the
  // front at start_s and is d_m into it d_m / V later.
  AtmosphereSpec spec;
  spec.gusts.push_back({2.0, 90.0, Eigen::Vector3d(0, 3.5, 0)});
  const Eigen::Vector3d v(30, 0, 0);
  const std::vector<Eigen::Vector3d> start = {{0, 0, 500}};
  Atmosphere air(spec, v, 500, 0.02, start);
  std::vector<Eigen::Vector3d> held;
  const std::vector<double> V = {30};
  for (const auto& [t, profile] : std::vector<std::pair<double, double>>{{1.0, 0.0}, {2.0, 0.0}, {3.5, 0.5}, {5.0, 1.0}, {9.0, 1.0}}) {
    const std::vector<Eigen::Vector3d> p = {start[0] + v * t};
    air.Sample(t, p, V, held);
    EXPECT_NEAR(held[0].y(), 3.5 * profile, 1e-12) << t;
  }
}

TEST(Atmosphere, TheSecondOrderStepIsVanLoansMatrixExponential) {
  // y'' + 2 y' + y = n: F = [[0, 1], [-1, -2]], G = [0, 1]', unit noise.
  Eigen::Matrix2d F;
  F << 0, 1, -1, -2;
  Eigen::Matrix2d GGt = Eigen::Matrix2d::Zero();
  GGt(1, 1) = 1;
  for (double r : {1e-4, 1e-2, 0.3, 0.49, 0.51, 2.0, 8.0}) {
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    M.topLeftCorner<2, 2>() = -F * r;
    M.topRightCorner<2, 2>() = GGt * r;
    M.bottomRightCorner<2, 2>() = F.transpose() * r;
    const Eigen::Matrix4d E = M.exp();
    const Eigen::Matrix2d phi = E.bottomRightCorner<2, 2>().transpose();
    const Eigen::Matrix2d qd = phi * E.topRightCorner<2, 2>();
    const SecondOrderStep s = DrydenSecondOrderStep(r);
    EXPECT_LT((s.phi - phi).norm(), 1e-12 * (1 + phi.norm())) << r;
    EXPECT_LT((s.qd - qd).cwiseAbs().maxCoeff(), 1e-13 + 1e-9 * qd.cwiseAbs().maxCoeff()) << r;
    // Stationary: P = Phi P Phi' + Qd.
    const Eigen::Matrix2d P = DrydenSecondOrderStationary();
    EXPECT_LT((phi * P * phi.transpose() + s.qd - P).norm(), 1e-12) << r;
  }
  // The output's stationary variance is 1: [1, sqrt 3] P [1, sqrt 3]'.
  const Eigen::Vector2d c(1, std::sqrt(3.0));
  EXPECT_NEAR(c.dot(DrydenSecondOrderStationary() * c), 1.0, 1e-15);
}

TEST(Atmosphere, ALongStreamHasTheDrydenVariance) {
  // r = dt / tau = 0.02, T = 4e5 dt = 8000 tau: the sampling error of the
  // variance is about 3 sigma^2 sqrt(2 tau / T) = 0.047 sigma^2.
  const double r = 0.02;
  const size_t n = 400000;
  const double tol = 3 * std::sqrt(2.0 / (n * r));
  for (bool second : {false, true}) {
    const std::vector<double> x = Stream(second, r, n);
    EXPECT_NEAR(Autocovariance(x, 0), 1.0, tol) << (second ? "v, w" : "u");
    EXPECT_NEAR(Mean(x), 0.0, 3 * std::sqrt(2.0 / (n * r))) << (second ? "v, w" : "u");
  }
}

TEST(Atmosphere, TheAutocorrelationsAreDrydens) {
  // R_u(xi) = sigma^2 e^(-xi / L); R_w(xi) = sigma^2 (1 - xi / 2L) e^(-xi / L),
  // which crosses zero at xi = 2L. Lags in samples of r = 0.02 (L = 50 samples).
  const double r = 0.02;
  const size_t n = 1000000;
  const std::vector<double> u = Stream(false, r, n, 11), w = Stream(true, r, n, 12);
  const double tol = 0.05;
  for (int lag : {10, 25, 50, 100, 150}) {
    const double xi_over_L = lag * r;
    EXPECT_NEAR(Autocovariance(u, lag), std::exp(-xi_over_L), tol) << "u, lag " << lag;
    EXPECT_NEAR(Autocovariance(w, lag), (1 - xi_over_L / 2) * std::exp(-xi_over_L), tol) << "w, lag " << lag;
  }
  // The zero crossing: positive before 2L, negative after.
  EXPECT_GT(Autocovariance(w, 70), 0.0);
  EXPECT_LT(Autocovariance(w, 130), 0.0);
}

// In-place radix-2 FFT (n a power of two).
void Fft(std::vector<std::complex<double>>& a) {
  const size_t n = a.size();
  for (size_t i = 1, j = 0; i < n; ++i) {
    size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (size_t len = 2; len <= n; len <<= 1) {
    const std::complex<double> w = std::polar(1.0, -2 * kPi / static_cast<double>(len));
    for (size_t i = 0; i < n; i += len) {
      std::complex<double> wk = 1;
      for (size_t k = 0; k < len / 2; ++k, wk *= w) {
        const std::complex<double> t = a[i + k + len / 2] * wk;
        a[i + k + len / 2] = a[i + k] - t;
        a[i + k] += t;
      }
    }
  }
}

// Welch's two-sided PSD estimate (per rad/s, dt = 1): Hann windows of m
// samples, half overlapping. S(w_k) at w_k = 2 pi k / m, k < m / 2.
std::vector<double> Welch(const std::vector<double>& x, size_t m) {
  std::vector<double> window(m), psd(m / 2, 0.0);
  double norm = 0;
  for (size_t i = 0; i < m; ++i) {
    window[i] = 0.5 - 0.5 * std::cos(2 * kPi * static_cast<double>(i) / static_cast<double>(m));
    norm += window[i] * window[i];
  }
  int segments = 0;
  std::vector<std::complex<double>> a(m);
  for (size_t start = 0; start + m <= x.size(); start += m / 2, ++segments) {
    for (size_t i = 0; i < m; ++i) a[i] = x[start + i] * window[i];
    Fft(a);
    for (size_t k = 0; k < m / 2; ++k) psd[k] += std::norm(a[k]) / norm;
  }
  for (double& p : psd) p /= segments;
  return psd;
}

TEST(Atmosphere, TheWelchSpectrumIsDrydensWithinOneDecibel) {
  // Time in samples (dt = 1), tau = 1 / r samples. Dryden's two-sided PSDs
  // for unit sigma: S_u = 2 tau / (1 + tau^2 w^2), S_w = tau (1 + 3 tau^2
  // w^2) / (1 + tau^2 w^2)^2. Compared in bands over [0.1 / tau, 0.2 pi].
  const double r = 0.05, tau = 1 / r;
  const size_t m = 8192, n = 120 * m;
  const std::vector<double> u = Stream(false, r, n, 21), w = Stream(true, r, n, 22);
  const std::vector<double> su = Welch(u, m), sw = Welch(w, m);
  const double lo = 0.1 / tau, hi = 0.2 * kPi;
  const int bands = 10;
  for (int b = 0; b < bands; ++b) {
    const double w0 = lo * std::pow(hi / lo, static_cast<double>(b) / bands);
    const double w1 = lo * std::pow(hi / lo, static_cast<double>(b + 1) / bands);
    double est_u = 0, est_w = 0, th_u = 0, th_w = 0;
    int bins = 0;
    for (size_t k = 1; k < m / 2; ++k) {
      const double om = 2 * kPi * static_cast<double>(k) / static_cast<double>(m);
      if (om < w0 || om >= w1) continue;
      const double q = tau * tau * om * om;
      est_u += su[k];
      est_w += sw[k];
      th_u += 2 * tau / (1 + q);
      th_w += tau * (1 + 3 * q) / ((1 + q) * (1 + q));
      ++bins;
    }
    ASSERT_GT(bins, 0) << b;
    EXPECT_LT(std::abs(10 * std::log10(est_u / th_u)), 1.0) << "u, band " << w0 << ".." << w1 << " rad/sample";
    EXPECT_LT(std::abs(10 * std::log10(est_w / th_w)), 1.0) << "w, band " << w0 << ".." << w1 << " rad/sample";
  }
}

TEST(Atmosphere, TheSameSeedGivesTheSameStreamAndAnotherSeedAnother) {
  EXPECT_EQ(Stream(true, 0.01, 1000, 5), Stream(true, 0.01, 1000, 5));
  EXPECT_NE(Stream(true, 0.01, 1000, 5), Stream(true, 0.01, 1000, 6));
}

TEST(Atmosphere, AFrozenFieldIsFeltWhereItIsNotWhenItIsSampled) {
  // Two UAVs side by side feel the same turbulence; a UAV 30 m behind feels
  // at t + 30 m / V what the one ahead felt at t.
  AtmosphereSpec spec;
  spec.turbulence.model = TurbulenceModel::kDryden;
  spec.turbulence.field = TurbulenceField::kFrozen;
  const Eigen::Vector3d v(30, 0, 0);
  const double dt = 0.02;
  const std::vector<Eigen::Vector3d> start = {{30, 0, 500}, {30, 20, 500}, {0, 0, 500}};
  Atmosphere air(spec, v, 500, dt, start);
  std::vector<Eigen::Vector3d> held;
  const std::vector<double> V = {30, 30, 30};
  std::vector<Eigen::Vector3d> ahead;
  for (int k = 0; k <= 100; ++k) {
    const double t = k * dt;
    std::vector<Eigen::Vector3d> p;
    for (const auto& s : start) p.push_back(s + v * t);
    air.Sample(t, p, V, held);
    EXPECT_EQ(held[0], held[1]) << t;
    ahead.push_back(held[0]);
    if (k >= 50) EXPECT_LT((held[2] - ahead[static_cast<size_t>(k - 50)]).norm(), 1e-12) << t;  // 30 m / 30 m/s = 50 samples
  }
  EXPECT_GT(ahead.back().norm(), 0.0);
}

}  // namespace
}  // namespace uavform
