#pragma once
/// @file atmosphere.hpp
/// The air the formation flies in: a steady wind with an optional log
/// shear, Dryden turbulence (MIL-F-8785C / MIL-HDBK-1797) and 1 - cos
/// discrete gusts. Inertial frame x, y, z with z up; all velocities are the
/// air's velocity over the ground (m/s).
///
/// Mean wind, with h = z - ground_altitude_m the height above the ground:
///   shear "none":  W(h) = W_20
///   shear "log":   W(h) = W_20 ln(h / z0) / ln(h_20 / z0),  h_20 = 6.096 m (20 ft),
///                  h clipped to [z0, 304.8 m]: no wind below z0, the 1000 ft
///                  value above 1000 ft (MIL-F-8785C).
///
/// Dryden turbulence, with h in ft clipped at 10 ft and W20 the wind at 20 ft:
///   h <= 1000 ft:  L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
///                  sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4
///   h >= 2000 ft:  L_u = L_v = L_w = 1750 ft, sigma from the exceedance curves of
///                  MIL-F-8785C Fig. 7 (light: 1e-2, moderate: 1e-3, severe: 1e-5)
///   between:       linear in h, as JSBSim's FGWinds does.
/// Forming filters driven by unit white noise, tau = L / V:
///   H_u(s) = sigma_u sqrt(2 tau_u) / (1 + tau_u s)
///   H_v(s) = sigma_v sqrt(tau_v) (1 + sqrt(3) tau_v s) / (1 + tau_v s)^2, and H_w alike.
/// u is along the mean wind's horizontal direction (the cruise direction
/// where there is no mean wind), w vertical, v = z x u. Each filter is
/// discretised exactly for a step of r = V dt / L (DrydenStep): the first
/// order one as x' = a x + sqrt(1 - a^2) n, a = exp(-r); the second order
/// one by its transition matrix and noise covariance in closed form (the
/// same as Van Loan's matrix exponential). The state starts stationary, so
/// the variance is sigma^2 from the first sample.
///
/// Two fields: "per_uav" gives each UAV streams of its own, stepped in time
/// at its airspeed and height; "frozen" is one field in space, a function of
/// the along-track coordinate xi = (p - W_ref t) . e of the air mass
/// (Taylor's hypothesis; W_ref the mean wind at the scene's altitude, e the
/// cruise air-velocity direction), stepped once per control sample at the
/// cruise airspeed, at the scene's altitude: nearby UAVs feel the same gust,
/// the one ahead first.
///
/// A discrete gust: v = (V_m / 2) (1 - cos(pi x / d_m)) for 0 <= x <= d_m,
/// then V_m, where x is how far the UAV has flown into it: its xi minus the
/// gust front's, the front being where the centroid of the UAVs' starting
/// positions, moving at the cruise velocity, is at start_s.
///
/// Turbulence and gusts are evaluated at the control samples and held in
/// between (Atmosphere::Sample), so that noise never drives the integrator's
/// step size; the mean wind is a smooth function of height.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "sim/random_stream.hpp"

namespace uavform {

/// W20 of MIL-F-8785C's light, moderate and severe turbulence: 15, 30 and 45 kt.
inline constexpr double kW20Light_mps = 15 * 1852.0 / 3600.0;
inline constexpr double kW20Moderate_mps = 30 * 1852.0 / 3600.0;
inline constexpr double kW20Severe_mps = 45 * 1852.0 / 3600.0;
/// The heights of the log shear law: 20 ft, where the wind is given, and
/// 1000 ft, above which it holds.
inline constexpr double kShearReferenceHeight_m = 6.096;
inline constexpr double kShearTopHeight_m = 304.8;

enum class ShearModel { kNone, kLog };
enum class TurbulenceModel { kNone, kDryden };
enum class TurbulenceField { kFrozen, kPerUav };
const char* ToString(ShearModel m);       ///< "none", "log"
const char* ToString(TurbulenceModel m);  ///< "none", "dryden"
const char* ToString(TurbulenceField f);  ///< "frozen", "per_uav"

/// [wind]
struct WindSpec {
  Eigen::Vector3d steady_mps = Eigen::Vector3d::Zero();  ///< at 20 ft above ground with log shear, everywhere with none
  ShearModel shear = ShearModel::kNone;
  double z0_m = 0.6096;          ///< surface roughness: 2 ft, away from terminal areas (MIL-F-8785C)
  double ground_altitude_m = 0;  ///< the ground's z
};

/// [turbulence]
struct TurbulenceSpec {
  TurbulenceModel model = TurbulenceModel::kNone;
  double w20_mps = kW20Moderate_mps;  ///< the wind at 20 ft that sets the intensity
  TurbulenceField field = TurbulenceField::kFrozen;
  std::uint64_t seed = 1;
};

/// [[gust]]
struct GustSpec {
  double start_s = 0;
  double length_m = 120;  ///< d_m
  Eigen::Vector3d amplitude_mps = Eigen::Vector3d::Zero();  ///< V_m, inertial
};

struct AtmosphereSpec {
  WindSpec wind;
  TurbulenceSpec turbulence;
  std::vector<GustSpec> gusts;
  /// No wind, turbulence or gust: the run is the calm-air model exactly.
  bool calm() const;
};

/// The mean wind (steady and shear) at height z_m, and its derivative dW/dz.
Eigen::Vector3d MeanWind(const WindSpec& w, double z_m);
Eigen::Vector3d MeanWindGradient(const WindSpec& w, double z_m);

/// Dryden scale lengths (m) and intensities (m/s) at height_m above the ground.
struct DrydenScales {
  double L_u_m = 0, L_v_m = 0, L_w_m = 0;
  double sigma_u_mps = 0, sigma_v_mps = 0, sigma_w_mps = 0;
};
DrydenScales DrydenScalesAt(double height_m, double w20_mps);

/// sigma of MIL-F-8785C Fig. 7 at height_ft for W20 (ft/s): the light,
/// moderate and severe curves at W20 = 15, 30 and 45 kt, linear in W20
/// between them, clamped to severe above 45 kt, and below 15 kt the light
/// curve times W20 / 15 kt (proportional, as the low-altitude sigma_w =
/// 0.1 W20 is, so that W20 = 0 is calm air at every height).
double HighAltitudeSigma_ftps(double height_ft, double w20_mps);

/// One exact step of the second-order filter's state for r = step / L.
/// In the time theta = t / tau the filter is y'' + 2 y' + y = n (unit white
/// noise) with the output y + sqrt(3) y', whose stationary variance is 1;
/// the state (y, y') steps as x' = Phi x + noise of covariance Qd:
///   Phi = e^-r [[1 + r, r], [-r, 1 - r]],
///   Qd = [[I2, I1 - I2], [I1 - I2, I0 - 2 I1 + I2]],  I_n = int_0^r s^n e^-2s ds.
struct SecondOrderStep {
  Eigen::Matrix2d phi, qd;
};
SecondOrderStep DrydenSecondOrderStep(double r);
/// The stationary covariance of that state: diag(1/4, 1/4).
Eigen::Matrix2d DrydenSecondOrderStationary();
/// Its output per unit sigma: y + sqrt(3) y'.
double DrydenSecondOrderOutput(const Eigen::Vector2d& state);

/// A Dryden component stream: first order (u) or second order (v, w), per
/// unit sigma, driven by a RandomStream of (seed, index, key).
class DrydenStream {
 public:
  DrydenStream(bool second_order, std::uint64_t seed, long index, const char* key);
  /// Advances by r = step / L (> 0) and returns the new output (unit sigma).
  double Step(double r);
  double value() const { return value_; }

 private:
  bool second_order_;
  RandomStream noise_;
  Eigen::Vector2d x_ = Eigen::Vector2d::Zero();  ///< first order: x_[0] alone
  double value_ = 0;
};

/// The 1 - cos gust profile at x_m into a gust of length_m: 0 before, 1 after.
double GustProfile(double x_m, double length_m);

/// The atmosphere of one run. Sample() at every control sample gives the
/// held part of the wind (turbulence and gusts) at each UAV.
class Atmosphere {
 public:
  /// cruise_velocity_mps: the formation's ground velocity; altitude_m: the
  /// scene's (the frozen field's height); start_positions_m: the UAVs at t = 0.
  Atmosphere(const AtmosphereSpec& spec, const Eigen::Vector3d& cruise_velocity_mps, double altitude_m,
             double control_period_s, std::span<const Eigen::Vector3d> start_positions_m);
  Atmosphere(const Atmosphere&) = delete;
  Atmosphere& operator=(const Atmosphere&) = delete;
  ~Atmosphere();

  const AtmosphereSpec& spec() const { return spec_; }
  Eigen::Vector3d Mean(double z_m) const { return MeanWind(spec_.wind, z_m); }
  Eigen::Vector3d MeanGradient(double z_m) const { return MeanWindGradient(spec_.wind, z_m); }
  /// The turbulence and gusts at t (a control sample, called in increasing
  /// t) for each UAV at positions_m flying at airspeeds_mps, into held_mps.
  void Sample(double t_s, std::span<const Eigen::Vector3d> positions_m, std::span<const double> airspeeds_mps,
              std::vector<Eigen::Vector3d>& held_mps);

 private:
  struct Field;
  Eigen::Vector3d Turbulence(int uav, double t_s, const Eigen::Vector3d& p, double airspeed_mps);
  double AlongTrack(const Eigen::Vector3d& p, double t_s) const;

  AtmosphereSpec spec_;
  double control_period_s_;
  double altitude_m_;
  Eigen::Vector3d reference_wind_mps_;  ///< the mean wind at the scene's altitude: the air mass's motion
  Eigen::Vector3d along_;               ///< e: the cruise air-velocity direction
  Eigen::Matrix3d uvw_;                 ///< columns: the directions of u, v, w
  double cruise_airspeed_mps_;
  std::vector<double> gust_front_xi_m_;
  std::vector<std::array<DrydenStream, 3>> per_uav_;
  std::unique_ptr<Field> frozen_;
};

}  // namespace uavform
