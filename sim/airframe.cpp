#include "sim/airframe.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "sim/units.hpp"

namespace uavform {

double WrapPi(double angle_rad) {
  // fmod is exact, so where angle + pi is already in (0, 2 pi) it returns
  // its argument: skip the call there (the autopilot's heading error, in
  // every right-hand side, is nearly always that case).
  const double shifted = angle_rad + kPi;
  if (shifted > 0.0 && shifted < 2.0 * kPi) return shifted - kPi;
  double a = std::fmod(shifted, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

double IsaDensity_kgpm3(double altitude_m) {
  constexpr double kRho0 = 1.225;        // kg/m^3, sea level
  constexpr double kT0 = 288.15;         // K
  constexpr double kLapse = 0.0065;      // K/m
  constexpr double kR = 287.05287;       // J/(kg K), dry air
  constexpr double kExponent = kStandardGravity_mps2 / (kR * kLapse) - 1.0;  // 4.2559
  if (!(altitude_m > -1000.0 && altitude_m < 11000.0)) {
    std::ostringstream msg;
    msg << "IsaDensity_kgpm3(): altitude " << altitude_m << " m is outside the ISA troposphere [-1000, 11000) m";
    throw std::invalid_argument(msg.str());
  }
  return kRho0 * std::pow(1.0 - kLapse * altitude_m / kT0, kExponent);
}

AeroForces Aerodynamics(double V_mps, double alpha_rad, const Airframe& a, const Environment& env) {
  const double qbar_S = 0.5 * env.density_kgpm3 * V_mps * V_mps * a.wing_area_m2;
  const double cl = a.cl0 + a.cl_alpha_per_rad * alpha_rad;
  const double cd = a.cd0 + a.k_induced * cl * cl;
  return {qbar_S * cl, qbar_S * cd};
}

UavStateRate Dynamics(const UavState& s, const UavInput& u, const Airframe& a, const Environment& env, const AirMotion& air) {
  UavStateRate r = Dynamics(s, u, a, env);
  const double cg = std::cos(s.gamma_rad), sg = std::sin(s.gamma_rad), cp = std::cos(s.psi_rad), sp = std::sin(s.psi_rad);
  const Eigen::Vector3d& w = air.wind_mps;
  const Eigen::Vector3d& dw = air.wind_rate_mps2;
  r.dx_mps += w.x();
  r.dy_mps += w.y();
  r.dz_mps += w.z();
  r.dV_mps2 -= dw.x() * cg * cp + dw.y() * cg * sp + dw.z() * sg;
  r.dgamma_radps -= (-dw.x() * sg * cp - dw.y() * sg * sp + dw.z() * cg) / s.V_mps;
  r.dpsi_radps -= (-dw.x() * sp + dw.y() * cp) / (s.V_mps * cg);
  return r;
}

UavStateRate Dynamics(const UavState& s, const UavInput& u, const Airframe& a, const Environment& env) {
  const AeroForces f = Aerodynamics(s.V_mps, u.alpha_rad, a, env);
  const double m = a.mass_kg;
  const double g = env.gravity_mps2;
  const double cg = std::cos(s.gamma_rad), sg = std::sin(s.gamma_rad);
  const double normal_N = u.thrust_N * std::sin(u.alpha_rad) + f.lift_N;  // force normal to the path, in the symmetry plane
  UavStateRate r;
  r.dx_mps = s.V_mps * cg * std::cos(s.psi_rad);
  r.dy_mps = s.V_mps * cg * std::sin(s.psi_rad);
  r.dz_mps = s.V_mps * sg;
  r.dV_mps2 = (u.thrust_N * std::cos(u.alpha_rad) - f.drag_N) / m - g * sg;
  r.dgamma_radps = (normal_N * std::cos(u.sigma_rad) - m * g * cg) / (m * s.V_mps);
  r.dpsi_radps = normal_N * std::sin(u.sigma_rad) / (m * s.V_mps * cg);
  return r;
}

namespace {

void RequireFinite(const char* name, double v) {
  if (!std::isfinite(v)) {
    std::ostringstream msg;
    msg << "SolveTrim(): " << name << " must be finite, got " << v;
    throw std::invalid_argument(msg.str());
  }
}
void RequirePositive(const char* name, double v) {
  if (!(std::isfinite(v) && v > 0.0)) {
    std::ostringstream msg;
    msg << "SolveTrim(): " << name << " must be finite and positive, got " << v;
    throw std::invalid_argument(msg.str());
  }
}
void RequireNonNegative(const char* name, double v) {
  if (!(std::isfinite(v) && v >= 0.0)) {
    std::ostringstream msg;
    msg << "SolveTrim(): " << name << " must be finite and not negative, got " << v;
    throw std::invalid_argument(msg.str());
  }
}

std::string Short(double v, int digits) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace

namespace {

void CheckTrimInput(double V_mps, const Airframe& a, const Environment& env, double gamma_rad) {
  RequirePositive("V_mps", V_mps);
  if (!(std::abs(gamma_rad) < 0.5 * M_PI)) {
    throw std::invalid_argument("SolveTrim(): gamma_rad must be finite and within (-90, 90) deg, got " + Short(gamma_rad, 6));
  }
  RequirePositive("mass_kg", a.mass_kg);
  RequirePositive("wing_area_m2", a.wing_area_m2);
  RequireFinite("cl0", a.cl0);
  RequirePositive("cl_alpha_per_rad", a.cl_alpha_per_rad);
  RequireNonNegative("cd0", a.cd0);
  RequireNonNegative("k_induced", a.k_induced);
  RequirePositive("density_kgpm3", env.density_kgpm3);
  RequirePositive("gravity_mps2", env.gravity_mps2);
}

// h(alpha) = L + (D + m g sin(gamma)) tan(alpha) - m g cos(gamma) (the thrust
// T = (D + m g sin(gamma)) / cos(alpha) makes dV/dt = 0) and its derivative;
// L' = qS C_Lalpha, D' = qS 2 kappa C_L C_Lalpha.
class TrimEquation {
 public:
  struct Eval {
    double h, dh, lift, drag;
  };

  TrimEquation(double V_mps, const Airframe& a, const Environment& env, double gamma_rad)
      : V_(V_mps), gamma_(gamma_rad), a_(a), weight_N_(a.mass_kg * env.gravity_mps2),
        qS_(0.5 * env.density_kgpm3 * V_mps * V_mps * a.wing_area_m2) {
    if (!std::isfinite(qS_) || !std::isfinite(weight_N_)) {
      std::ostringstream msg;
      msg << "SolveTrim(): the dynamic pressure or the weight at V = " << V_mps << " m/s overflows";
      throw std::invalid_argument(msg.str());
    }
    along_N_ = weight_N_ * std::sin(gamma_rad);
    normal_N_ = weight_N_ * std::cos(gamma_rad);
  }

  Eval operator()(double alpha) const {
    const double cl = a_.cl0 + a_.cl_alpha_per_rad * alpha;
    const double lift = qS_ * cl, drag = qS_ * (a_.cd0 + a_.k_induced * cl * cl);
    const double t = std::tan(alpha), c = std::cos(alpha);
    const double dh = qS_ * a_.cl_alpha_per_rad * (1.0 + 2.0 * a_.k_induced * cl * t) + (drag + along_N_) / (c * c);
    return Eval{lift + (drag + along_N_) * t - normal_N_, dh, lift, drag};
  }

  // "no level trim at V = ..." or "no trim at V = ... and gamma = ...".
  std::string What() const {
    return gamma_ == 0.0 ? "no level trim at V = " + Short(V_, 6) + " m/s"
                         : "no trim at V = " + Short(V_, 6) + " m/s and gamma = " + Short(RadToDeg(gamma_), 4) + " deg";
  }
  double V() const { return V_; }
  double weight_N() const { return weight_N_; }
  double along_N() const { return along_N_; }
  double normal_N() const { return normal_N_; }
  bool level() const { return gamma_ == 0.0; }

 private:
  double V_, gamma_;
  const Airframe& a_;
  double weight_N_, qS_, along_N_ = 0, normal_N_ = 0;
};

// h on a 0.25 deg grid over [-30, 30] deg and the bracket [alpha_best,
// alpha_best+1] with a sign change whose root lies nearest alpha = 0; a
// TrimError saying by how much h misses when it has one sign throughout.
struct TrimBracket {
  double lo, hi, h_lo, h_hi;
};
TrimBracket BracketTrim(const TrimEquation& eq) {
  constexpr int kGrid = 240;  // 0.25 deg steps over [-30, 30] deg
  const double step = 2.0 * kTrimAlphaMax_rad / kGrid;
  std::vector<double> grid_alpha(kGrid + 1), grid_h(kGrid + 1);
  for (int i = 0; i <= kGrid; ++i) {
    grid_alpha[i] = i == kGrid ? kTrimAlphaMax_rad : -kTrimAlphaMax_rad + i * step;
    const TrimEquation::Eval e = eq(grid_alpha[i]);
    if (!std::isfinite(e.lift) || !std::isfinite(e.drag) || !std::isfinite(e.h)) {
      std::ostringstream msg;
      msg << "SolveTrim(): the aerodynamic forces at V = " << eq.V() << " m/s overflow (lift or drag is not finite at alpha = "
          << Short(RadToDeg(grid_alpha[i]), 6) << " deg)";
      throw std::invalid_argument(msg.str());
    }
    grid_h[i] = e.h;
  }
  int best = -1;
  for (int i = 0; i < kGrid; ++i) {
    const bool change = (grid_h[i] <= 0.0 && grid_h[i + 1] >= 0.0) || (grid_h[i] >= 0.0 && grid_h[i + 1] <= 0.0);
    if (!change) continue;
    const double mid = 0.5 * (grid_alpha[i] + grid_alpha[i + 1]);
    if (best < 0 || std::abs(mid) < std::abs(0.5 * (grid_alpha[best] + grid_alpha[best + 1]))) best = i;
  }
  if (best >= 0) return {grid_alpha[best], grid_alpha[best + 1], grid_h[best], grid_h[best + 1]};
  // h has one sign over the whole range: say by how much it misses.
  const std::string range = eq.What() + " with alpha in [" + Short(-RadToDeg(kTrimAlphaMax_rad), 6) + ", " +
                            Short(RadToDeg(kTrimAlphaMax_rad), 6) + "] deg: lift and the thrust's vertical part carry ";
  const bool too_little = grid_h[0] < 0.0;
  int k = 0;
  for (int i = 1; i <= kGrid; ++i) {
    if (too_little ? grid_h[i] > grid_h[k] : grid_h[i] < grid_h[k]) k = i;
  }
  const double ratio = (grid_h[k] + eq.normal_N()) / eq.normal_N();
  throw TrimError(range + (too_little ? "at most " : "at least ") + Short(ratio, 4) +
                  (eq.level() ? " times the weight (" : " times the weight's part normal to the path (") +
                  Short(eq.normal_N(), 5) + " N), at alpha = " + Short(RadToDeg(grid_alpha[k]), 4) + " deg");
}

}  // namespace

Trim SolveTrim(double V_mps, const Airframe& a, const Environment& env, double gamma_rad) {
  CheckTrimInput(V_mps, a, env, gamma_rad);
  const TrimEquation eq(V_mps, a, env, gamma_rad);
  const TrimBracket br = BracketTrim(eq);
  // Newton on h, kept inside the bracket by bisection.
  double lo = br.lo, hi = br.hi;
  const bool rising = br.h_lo <= 0.0;  // h(lo) <= 0 <= h(hi), or the reverse
  double alpha = br.h_lo == 0.0 ? lo : br.h_hi == 0.0 ? hi : 0.5 * (lo + hi);
  Trim t;
  t.V_mps = V_mps;
  constexpr int kMaxIterations = 100;
  const double h_tol = 1e-15 * eq.weight_N();
  for (int it = 1; it <= kMaxIterations; ++it) {
    t.iterations = it;
    const TrimEquation::Eval e = eq(alpha);
    if (std::abs(e.h) <= h_tol || hi - lo <= 1e-16) break;
    if ((e.h < 0.0) == rising) lo = alpha; else hi = alpha;
    const double newton = alpha - e.h / e.dh;
    alpha = (newton > lo && newton < hi) ? newton : 0.5 * (lo + hi);
  }
  const TrimEquation::Eval e = eq(alpha);
  const double thrust = (e.drag + eq.along_N()) / std::cos(alpha);
  if (thrust < 0.0) {
    throw TrimError(eq.What() + ": the descent needs a thrust of " + Short(thrust, 4) +
                    " N (the path is steeper than the airframe's glide at this airspeed)");
  }
  const double r1 = (thrust * std::cos(alpha) - e.drag - eq.along_N()) / a.mass_kg;
  const double r2 = (thrust * std::sin(alpha) + e.lift - eq.normal_N()) / a.mass_kg;
  t.residual = std::max(std::abs(r1), std::abs(r2));
  if (!(t.residual < 1e-9)) {
    throw TrimError(eq.What() + ": the residual stayed at " + Short(t.residual, 3) + " m/s^2 near alpha = " +
                    Short(RadToDeg(alpha), 4) + " deg");
  }
  t.alpha_rad = alpha;
  t.thrust_N = thrust;
  return t;
}

}  // namespace uavform
