#include "sim/atmosphere.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

namespace uavform {
namespace {

constexpr double kFtPerM = 1.0 / 0.3048;
constexpr double kMPerFt = 0.3048;

// MIL-F-8785C Fig. 7: sigma (ft/s) against height (ft) for the
// probability-of-exceedance curves of light (1e-2), moderate (1e-3) and
// severe (1e-5) turbulence (the table JSBSim's FGWinds carries, rows 3, 4, 6).
constexpr double kPoeHeights_ft[] = {500, 1750, 3750, 7500, 15000, 25000, 35000, 45000, 55000, 65000, 75000, 80000};
constexpr double kPoeLight_ftps[] = {6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0, 0, 0, 0, 0};
constexpr double kPoeModerate_ftps[] = {8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0, 0, 0};
constexpr double kPoeSevere_ftps[] = {15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1};

double Table(const double* values, double h_ft) {
  constexpr int n = sizeof kPoeHeights_ft / sizeof kPoeHeights_ft[0];
  if (h_ft <= kPoeHeights_ft[0]) return values[0];
  for (int i = 1; i < n; ++i) {
    if (h_ft <= kPoeHeights_ft[i]) {
      const double u = (h_ft - kPoeHeights_ft[i - 1]) / (kPoeHeights_ft[i] - kPoeHeights_ft[i - 1]);
      return values[i - 1] + u * (values[i] - values[i - 1]);
    }
  }
  return values[n - 1];
}

// I_n(r) = int_0^r s^n e^-2s ds: a series where the closed form would
// cancel (r < 0.5), the closed form beyond.
double ExpIntegral(int n, double r) {
  if (r < 0.5) {
    double sum = 0, term = 1;  // (-2)^k r^k / k!
    for (int k = 0; k < 40; ++k) {
      sum += term * std::pow(r, n + 1) / (n + 1 + k);
      term *= -2.0 * r / (k + 1);
      if (std::abs(term) < 1e-20) break;
    }
    return sum;
  }
  const double e = std::exp(-2.0 * r);
  switch (n) {
    case 0: return (1 - e) / 2;
    case 1: return (1 - e * (1 + 2 * r)) / 4;
    default: return (1 - e * (1 + 2 * r + 2 * r * r)) / 4;
  }
}

Eigen::Vector3d Horizontal(const Eigen::Vector3d& v) { return {v.x(), v.y(), 0.0}; }

// The log-law factor ln(h / z0) / ln(h_20 / z0) with h clipped to [z0, 1000 ft].
double ShearFactor(const WindSpec& w, double z_m) {
  const double h = std::clamp(z_m - w.ground_altitude_m, w.z0_m, kShearTopHeight_m);
  return std::log(h / w.z0_m) / std::log(kShearReferenceHeight_m / w.z0_m);
}

}  // namespace

const char* ToString(ShearModel m) { return m == ShearModel::kLog ? "log" : "none"; }
const char* ToString(TurbulenceModel m) { return m == TurbulenceModel::kDryden ? "dryden" : "none"; }
const char* ToString(TurbulenceField f) { return f == TurbulenceField::kPerUav ? "per_uav" : "frozen"; }

bool AtmosphereSpec::calm() const {
  return wind.steady_mps.isZero(0.0) && turbulence.model == TurbulenceModel::kNone && gusts.empty();
}

Eigen::Vector3d MeanWind(const WindSpec& w, double z_m) {
  if (w.shear == ShearModel::kNone) return w.steady_mps;
  return w.steady_mps * ShearFactor(w, z_m);
}

Eigen::Vector3d MeanWindGradient(const WindSpec& w, double z_m) {
  if (w.shear == ShearModel::kNone) return Eigen::Vector3d::Zero();
  const double h = z_m - w.ground_altitude_m;
  if (h <= w.z0_m || h >= kShearTopHeight_m) return Eigen::Vector3d::Zero();
  return w.steady_mps / (h * std::log(kShearReferenceHeight_m / w.z0_m));
}

double HighAltitudeSigma_ftps(double height_ft, double w20_mps) {
  const double light = Table(kPoeLight_ftps, height_ft), moderate = Table(kPoeModerate_ftps, height_ft),
               severe = Table(kPoeSevere_ftps, height_ft);
  if (w20_mps <= kW20Light_mps) return light * std::max(0.0, w20_mps) / kW20Light_mps;
  if (w20_mps <= kW20Moderate_mps) return light + (w20_mps - kW20Light_mps) / (kW20Moderate_mps - kW20Light_mps) * (moderate - light);
  if (w20_mps <= kW20Severe_mps) return moderate + (w20_mps - kW20Moderate_mps) / (kW20Severe_mps - kW20Moderate_mps) * (severe - moderate);
  return severe;
}

DrydenScales DrydenScalesAt(double height_m, double w20_mps) {
  const double h = std::max(10.0, height_m * kFtPerM);  // ft, clipped at 10 ft
  const double w20_ftps = w20_mps * kFtPerM;
  double L_u, L_w, sigma_u, sigma_w;
  if (h <= 1000) {
    const double k = 0.177 + 0.000823 * h;
    L_w = h;
    L_u = h / std::pow(k, 1.2);
    sigma_w = 0.1 * w20_ftps;
    sigma_u = sigma_w / std::pow(k, 0.4);
  } else if (h <= 2000) {
    // Linear between the low-altitude values at 1000 ft (where L_u = L_w =
    // 1000 ft and sigma_u = sigma_w = 0.1 W20) and the high-altitude ones.
    const double u = (h - 1000) / 1000;
    L_u = L_w = 1000 + u * 750;
    sigma_u = sigma_w = 0.1 * w20_ftps + u * (HighAltitudeSigma_ftps(h, w20_mps) - 0.1 * w20_ftps);
  } else {
    L_u = L_w = 1750;
    sigma_u = sigma_w = HighAltitudeSigma_ftps(h, w20_mps);
  }
  return {L_u * kMPerFt, L_u * kMPerFt, L_w * kMPerFt, sigma_u * kMPerFt, sigma_u * kMPerFt, sigma_w * kMPerFt};
}

SecondOrderStep DrydenSecondOrderStep(double r) {
  SecondOrderStep s;
  const double e = std::exp(-r);
  s.phi << e * (1 + r), e * r, -e * r, e * (1 - r);
  const double i0 = ExpIntegral(0, r), i1 = ExpIntegral(1, r), i2 = ExpIntegral(2, r);
  s.qd << i2, i1 - i2, i1 - i2, i0 - 2 * i1 + i2;
  return s;
}

Eigen::Matrix2d DrydenSecondOrderStationary() { return Eigen::Matrix2d::Identity() * 0.25; }

double DrydenSecondOrderOutput(const Eigen::Vector2d& x) { return x[0] + std::sqrt(3.0) * x[1]; }

DrydenStream::DrydenStream(bool second_order, std::uint64_t seed, long index, const char* key)
    : second_order_(second_order), noise_(seed, index, key) {
  // A stationary start: the variance is sigma^2 from the first sample.
  if (second_order_) {
    x_ = {0.5 * noise_.Normal(), 0.5 * noise_.Normal()};
    value_ = DrydenSecondOrderOutput(x_);
  } else {
    x_[0] = noise_.Normal();
    value_ = x_[0];
  }
}

double DrydenStream::Step(double r) {
  if (!(r > 0) || !std::isfinite(r)) throw std::invalid_argument("DrydenStream::Step(): r must be positive and finite");
  if (!second_order_) {
    const double a = std::exp(-r);
    x_[0] = a * x_[0] + std::sqrt(-std::expm1(-2 * r)) * noise_.Normal();
    return value_ = x_[0];
  }
  const SecondOrderStep s = DrydenSecondOrderStep(r);
  // Cholesky factor of Qd, by hand: it is 2 x 2 and positive definite for r > 0.
  const double l11 = std::sqrt(s.qd(0, 0)), l21 = s.qd(1, 0) / l11;
  const double l22 = std::sqrt(std::max(0.0, s.qd(1, 1) - l21 * l21));
  const double n1 = noise_.Normal(), n2 = noise_.Normal();
  x_ = s.phi * x_ + Eigen::Vector2d(l11 * n1, l21 * n1 + l22 * n2);
  return value_ = DrydenSecondOrderOutput(x_);
}

double GustProfile(double x_m, double length_m) {
  if (x_m <= 0) return 0;
  if (x_m >= length_m) return 1;
  return 0.5 * (1 - std::cos(std::numbers::pi * x_m / length_m));
}

// The frozen field: u, v, w per unit sigma on a grid of xi, generated ahead
// of the foremost UAV and dropped behind the rearmost.
struct Atmosphere::Field {
  Field(std::uint64_t seed, double spacing_m, double start_xi_m, const DrydenScales& scales)
      : streams{DrydenStream(false, seed, -1, "u"), DrydenStream(true, seed, -1, "v"), DrydenStream(true, seed, -1, "w")},
        r{spacing_m / scales.L_u_m, spacing_m / scales.L_v_m, spacing_m / scales.L_w_m},
        spacing(spacing_m),
        first_xi(start_xi_m) {
    nodes.push_back({streams[0].value(), streams[1].value(), streams[2].value()});
  }
  // Linear between the nodes around xi (the first node for xi before it).
  Eigen::Vector3d At(double xi) {
    const double k = std::max(0.0, (xi - first_xi) / spacing);
    const auto i = static_cast<size_t>(k);
    while (nodes.size() < i + 2) {
      nodes.push_back({streams[0].Step(r[0]), streams[1].Step(r[1]), streams[2].Step(r[2])});
    }
    const double u = k - static_cast<double>(i);
    return (1 - u) * nodes[i] + u * nodes[i + 1];
  }
  // Forgets the nodes before xi.
  void DropBefore(double xi) {
    while (nodes.size() > 2 && first_xi + spacing < xi) {
      nodes.pop_front();
      first_xi += spacing;
    }
  }

  std::array<DrydenStream, 3> streams;
  std::array<double, 3> r;
  double spacing;
  double first_xi;
  std::deque<Eigen::Vector3d> nodes;
};

Atmosphere::Atmosphere(const AtmosphereSpec& spec, const Eigen::Vector3d& cruise_velocity_mps, double altitude_m,
                       double control_period_s, std::span<const Eigen::Vector3d> start_positions_m)
    : spec_(spec), control_period_s_(control_period_s), altitude_m_(altitude_m) {
  reference_wind_mps_ = MeanWind(spec.wind, altitude_m);
  const Eigen::Vector3d air = cruise_velocity_mps - reference_wind_mps_;
  cruise_airspeed_mps_ = air.norm();
  along_ = cruise_airspeed_mps_ > 0 ? Eigen::Vector3d(air / cruise_airspeed_mps_) : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d wind_h = Horizontal(reference_wind_mps_), cruise_h = Horizontal(cruise_velocity_mps);
  const Eigen::Vector3d u = wind_h.norm() > 1e-9 ? wind_h.normalized()
                            : cruise_h.norm() > 1e-9 ? cruise_h.normalized()
                                                     : Eigen::Vector3d::UnitX();
  uvw_.col(0) = u;
  uvw_.col(1) = Eigen::Vector3d::UnitZ().cross(u);
  uvw_.col(2) = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double first_xi = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : start_positions_m) {
    centroid += p / static_cast<double>(start_positions_m.size());
    first_xi = std::min(first_xi, AlongTrack(p, 0.0));
  }
  for (const GustSpec& g : spec.gusts) gust_front_xi_m_.push_back(AlongTrack(centroid + cruise_velocity_mps * g.start_s, g.start_s));
  const TurbulenceSpec& t = spec.turbulence;
  if (t.model == TurbulenceModel::kNone) return;
  if (t.field == TurbulenceField::kFrozen) {
    const DrydenScales scales = DrydenScalesAt(altitude_m - spec.wind.ground_altitude_m, t.w20_mps);
    frozen_ = std::make_unique<Field>(t.seed, cruise_airspeed_mps_ * control_period_s, first_xi - 10.0, scales);
  } else {
    for (long i = 0; i < static_cast<long>(start_positions_m.size()); ++i) {
      per_uav_.push_back({DrydenStream(false, t.seed, i, "u"), DrydenStream(true, t.seed, i, "v"), DrydenStream(true, t.seed, i, "w")});
    }
  }
}

Atmosphere::~Atmosphere() = default;

double Atmosphere::AlongTrack(const Eigen::Vector3d& p, double t_s) const { return (p - reference_wind_mps_ * t_s).dot(along_); }

Eigen::Vector3d Atmosphere::Turbulence(int uav, double t_s, const Eigen::Vector3d& p, double airspeed_mps) {
  const TurbulenceSpec& t = spec_.turbulence;
  if (t.model == TurbulenceModel::kNone) return Eigen::Vector3d::Zero();
  if (frozen_) {
    const DrydenScales s = DrydenScalesAt(altitude_m_ - spec_.wind.ground_altitude_m, t.w20_mps);
    const Eigen::Vector3d unit = frozen_->At(AlongTrack(p, t_s));
    return uvw_ * Eigen::Vector3d(s.sigma_u_mps * unit[0], s.sigma_v_mps * unit[1], s.sigma_w_mps * unit[2]);
  }
  const DrydenScales s = DrydenScalesAt(p.z() - spec_.wind.ground_altitude_m, t.w20_mps);
  std::array<DrydenStream, 3>& streams = per_uav_[static_cast<size_t>(uav)];
  if (t_s > 0) {
    const double step_m = std::max(airspeed_mps, 1e-3) * control_period_s_;
    streams[0].Step(step_m / s.L_u_m);
    streams[1].Step(step_m / s.L_v_m);
    streams[2].Step(step_m / s.L_w_m);
  }
  return uvw_ * Eigen::Vector3d(s.sigma_u_mps * streams[0].value(), s.sigma_v_mps * streams[1].value(),
                                s.sigma_w_mps * streams[2].value());
}

void Atmosphere::Sample(double t_s, std::span<const Eigen::Vector3d> positions_m, std::span<const double> airspeeds_mps,
                        std::vector<Eigen::Vector3d>& held_mps) {
  held_mps.resize(positions_m.size());
  double rearmost = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < positions_m.size(); ++i) {
    const Eigen::Vector3d& p = positions_m[i];
    const double xi = AlongTrack(p, t_s);
    rearmost = std::min(rearmost, xi);
    Eigen::Vector3d w = Turbulence(static_cast<int>(i), t_s, p, airspeeds_mps[i]);
    for (size_t g = 0; g < spec_.gusts.size(); ++g) {
      w += spec_.gusts[g].amplitude_mps * GustProfile(xi - gust_front_xi_m_[g], spec_.gusts[g].length_m);
    }
    held_mps[i] = w;
  }
  if (frozen_) frozen_->DropBefore(rearmost - 10.0);
}

}  // namespace uavform
