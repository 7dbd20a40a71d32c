#include "sim/sng.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace uavform {
namespace {

// One axis of the game: scalar data for the leader and n followers, with the
// coefficients of the policies (29)-(30), which do not change while
// Algorithm 1 iterates on the costates:
//   dV0 = g0 chi0 + sum_j gf_j chi_j,   dVj = -d dV0 - hf_j chi_j
// with g0 = (d sum_j b_j - b0) / (2 k^2 r0), gf_j = c b_j / (2 k rf),
// hf_j = b_j / (2 rf).
struct AxisGame {
  double w = 0, b0 = 0;
  int n = 0;
  double q0 = 0, r0 = 0, qf = 0, rf = 0, c = 0, d = 0, k = 0;
  double g0 = 0;
  double leader_state_cost = 0, follower_state_cost = 0;  // q w^2 / 2
  std::vector<double> coef;  // b_j, gf_j, hf_j, n each
  const double* b() const { return coef.data(); }
  const double* gf() const { return coef.data() + n; }
  const double* hf() const { return coef.data() + 2 * n; }
};

// Fills ag for axis a, reusing its storage.
void MakeAxisGame(const FormationDeviation& f, const GameWeights& g, int a, AxisGame& ag) {
  ag.w = f.w_m2[a];
  ag.b0 = f.b_leader_m[a];
  ag.n = static_cast<int>(f.b_follower_m.size());
  ag.q0 = g.q_leader[a];
  ag.r0 = g.r_leader[a];
  ag.qf = g.q_follower[a];
  ag.rf = g.r_follower[a];
  ag.c = g.c[a];
  ag.d = g.d[a];
  ag.k = 1.0 - ag.n * ag.c * ag.d;
  ag.coef.resize(3 * static_cast<size_t>(ag.n));
  double* b = ag.coef.data();
  double* gf = b + ag.n;
  double* hf = b + 2 * ag.n;
  double sum_b = 0;
  for (int j = 0; j < ag.n; ++j) {
    b[j] = f.b_follower_m[j][a];
    sum_b += b[j];
    gf[j] = 0.5 * ag.c * b[j] / (ag.rf * ag.k);
    hf[j] = 0.5 * b[j] / ag.rf;
  }
  ag.g0 = 0.5 * (ag.d * sum_b - ag.b0) / (ag.k * ag.r0 * ag.k);
  ag.leader_state_cost = 0.5 * ag.q0 * ag.w * ag.w;
  ag.follower_state_cost = 0.5 * ag.qf * ag.w * ag.w;
}

// Policies (29)-(30) on one axis. dvf holds n entries.
double AxisPolicies(const AxisGame& ag, double chi0, const double* chif, double* dvf) {
  const double* gf = ag.gf();
  const double* hf = ag.hf();
  double dv0 = ag.g0 * chi0;
  for (int j = 0; j < ag.n; ++j) dv0 += gf[j] * chif[j];
  for (int j = 0; j < ag.n; ++j) dvf[j] = -ag.d * dv0 - hf[j] * chif[j];
  return dv0;
}

struct AxisRates {
  double f = 0;      // sum B dV
  double scale = 0;  // sum |B dV|, to judge whether f vanished
};

AxisRates AxisRate(const AxisGame& ag, double dv0, const double* dvf) {
  AxisRates r;
  r.f = ag.b0 * dv0;
  r.scale = std::abs(ag.b0 * dv0);
  const double* b = ag.b();
  for (int j = 0; j < ag.n; ++j) {
    r.f += b[j] * dvf[j];
    r.scale += std::abs(b[j] * dvf[j]);
  }
  return r;
}

double LeaderUtility(const AxisGame& ag, double dv0, const double* dvf) {
  double u = dv0;
  for (int j = 0; j < ag.n; ++j) u += ag.c * dvf[j];
  return ag.leader_state_cost + ag.r0 * u * u;
}

double FollowerUtility(const AxisGame& ag, double dv0, double dvj) {
  const double v = dvj + ag.d * dv0;
  return ag.follower_state_cost + ag.rf * v * v;
}

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}

[[noreturn]] void Refuse(const std::string& what) { throw std::invalid_argument("SolveSng(): " + what); }

// The caller's data, checked before Algorithm 1 starts: it must never see a
// non-finite number (a NaN w would pass for an axis at rest).
void CheckSngInput(const FormationDeviation& f, const GameWeights& g, const SngSettings& s) {
  if (!f.w_m2.allFinite()) Refuse("w_m2 must be finite, got " + Vec(f.w_m2));
  if (!f.b_leader_m.allFinite()) Refuse("b_leader_m must be finite, got " + Vec(f.b_leader_m));
  for (size_t j = 0; j < f.b_follower_m.size(); ++j) {
    if (!f.b_follower_m[j].allFinite()) {
      Refuse("b_follower_m[" + std::to_string(j) + "] must be finite, got " + Vec(f.b_follower_m[j]));
    }
  }
  const std::pair<const char*, const Eigen::Vector3d*> positive[] = {
      {"q_leader", &g.q_leader}, {"r_leader", &g.r_leader}, {"q_follower", &g.q_follower}, {"r_follower", &g.r_follower}};
  for (const auto& [name, v] : positive) {
    if (!(v->allFinite() && v->minCoeff() > 0.0)) Refuse(std::string(name) + " must be finite and positive, got " + Vec(*v));
  }
  const std::pair<const char*, const Eigen::Vector3d*> non_negative[] = {{"c", &g.c}, {"d", &g.d}};
  for (const auto& [name, v] : non_negative) {
    if (!(v->allFinite() && v->minCoeff() >= 0.0)) {
      Refuse(std::string(name) + " must be finite and not negative, got " + Vec(*v));
    }
  }
  const int n = static_cast<int>(f.b_follower_m.size());
  const Eigen::Vector3d k = LeaderGainK(g, n);
  if (!(k.minCoeff() > 0.0)) {
    Refuse("K = 1 - N c d must be positive on every axis (policy (29)), got " + Vec(k) + " with N = " + std::to_string(n));
  }
  if (!(s.chi0.allFinite() && s.chi0.cwiseAbs().minCoeff() > 0.0)) {
    Refuse("chi0 must be finite with no zero component, got " + Vec(s.chi0));
  }
  if (!(std::isfinite(s.tolerance) && s.tolerance > 0.0)) {
    std::ostringstream v;
    v << s.tolerance;
    Refuse("tolerance must be finite and positive, got " + v.str());
  }
  if (s.max_iterations < 1) Refuse("max_iterations must be at least 1, got " + std::to_string(s.max_iterations));
}

}  // namespace

const char* ToString(AxisStatus s) {
  switch (s) {
    case AxisStatus::kIterated: return "iterated";
    case AxisStatus::kAtRest: return "at_rest";
    case AxisStatus::kDegenerate: return "degenerate";
    case AxisStatus::kDiverged: return "diverged";
  }
  return "unknown";
}

Eigen::Vector3d LeaderGainK(const GameWeights& g, int n_followers) {
  return Eigen::Vector3d::Ones() - n_followers * g.c.cwiseProduct(g.d);
}

SngPolicy EvaluatePolicies(const FormationDeviation& f, const GameWeights& g, const Eigen::Vector3d& chi_leader,
                           const std::vector<Eigen::Vector3d>& chi_follower) {
  const int n = static_cast<int>(f.b_follower_m.size());
  if (static_cast<int>(chi_follower.size()) != n) {
    throw std::invalid_argument("EvaluatePolicies(): one costate per follower is required");
  }
  SngPolicy p;
  p.dv_follower_mps.assign(n, Eigen::Vector3d::Zero());
  std::vector<double> chif(n), dvf(n);
  AxisGame ag;
  for (int a = 0; a < 3; ++a) {
    MakeAxisGame(f, g, a, ag);
    for (int j = 0; j < n; ++j) chif[j] = chi_follower[j][a];
    p.dv_leader_mps[a] = AxisPolicies(ag, chi_leader[a], chif.data(), dvf.data());
    for (int j = 0; j < n; ++j) p.dv_follower_mps[j][a] = dvf[j];
  }
  return p;
}

Utilities EvaluateUtilities(const FormationDeviation& f, const GameWeights& g, const SngPolicy& p) {
  const int n = static_cast<int>(f.b_follower_m.size());
  Utilities u;
  u.follower.assign(n, Eigen::Vector3d::Zero());
  std::vector<double> dvf(n);
  AxisGame ag;
  for (int a = 0; a < 3; ++a) {
    MakeAxisGame(f, g, a, ag);
    for (int j = 0; j < n; ++j) dvf[j] = p.dv_follower_mps[j][a];
    u.leader[a] = LeaderUtility(ag, p.dv_leader_mps[a], dvf.data());
    for (int j = 0; j < n; ++j) u.follower[j][a] = FollowerUtility(ag, p.dv_leader_mps[a], dvf[j]);
  }
  return u;
}

namespace {

// Whether warm can start axis a: every value there finite and of chi0's sign
// (a zero has neither sign).
bool WarmUsable(const SngWarmStart* warm, int n, double chi0, int a) {
  if (!warm || static_cast<int>(warm->chi_follower.size()) != n) return false;
  auto same_sign = [chi0](double v) { return std::isfinite(v) && (chi0 > 0 ? v > 0.0 : v < 0.0); };
  if (!same_sign(warm->chi_leader[a])) return false;
  for (const Eigen::Vector3d& c : warm->chi_follower) {
    if (!same_sign(c[a])) return false;
  }
  return true;
}

}  // namespace

namespace {

// Algorithm 1 on one axis from the costates (chi0, chif): where it stopped,
// and the last policy and costates (chif and dvf point into the work
// buffers).
struct AxisIteration {
  AxisStatus status = AxisStatus::kIterated;
  bool converged = false;
  double delta = 0;
  int iterations = 0;
  double chi0 = 0, dv0 = 0;
  AxisRates rate;
  double* chif = nullptr;
  double* dvf = nullptr;
};

AxisIteration IterateAxis(const AxisGame& ag, const SngSettings& s, int n, double chi0, double* chif, double* chif_next,
                          double* dvf, double* dvf_next) {
  AxisIteration out;
  double dv0 = AxisPolicies(ag, chi0, chif, dvf);
  AxisRates rate = AxisRate(ag, dv0, dvf);
  // Finite input can still overflow here (w^2, B dV): such an axis has no
  // usable policy, as when the iteration diverges.
  out.status = std::isfinite(dv0) && std::isfinite(rate.f) && std::isfinite(rate.scale) &&
                       std::isfinite(ag.leader_state_cost) && std::isfinite(ag.follower_state_cost)
                   ? AxisStatus::kIterated
                   : AxisStatus::kDiverged;
  const double* b = ag.b();
  const double* gf = ag.gf();
  const double* hf = ag.hf();
  while (out.status != AxisStatus::kDiverged && out.iterations < s.max_iterations) {
    if (!(std::abs(rate.f) > kDegenerateRate * rate.scale) || rate.f == 0.0) {
      out.status = AxisStatus::kDegenerate;
      out.converged = true;
      break;
    }
    ++out.iterations;
    // Steps 4-5: each player's HJB equation r_i + chi_i f = 0 at the new
    // policy, then steps 2-3: the policies from the updated costates. The
    // arithmetic is that of LeaderUtility, FollowerUtility, AxisPolicies and
    // AxisRate, operation for operation, in three passes over the followers
    // instead of six (this loop is a fifth of a closed-loop run).
    const double minus_inv_f = -1.0 / rate.f;
    double u = dv0;  // the leader's u = dV0 + sum_j C dVj
    double delta_f = 0;
    for (int j = 0; j < n; ++j) {
      u += ag.c * dvf[j];
      const double v = dvf[j] + ag.d * dv0;
      chif_next[j] = (ag.follower_state_cost + ag.rf * v * v) * minus_inv_f;
      delta_f = std::max(delta_f, std::abs(chif_next[j] - chif[j]));
    }
    const double chi0_next = (ag.leader_state_cost + ag.r0 * u * u) * minus_inv_f;
    out.delta = std::max(std::abs(chi0_next - chi0), delta_f);
    double dv0_next = ag.g0 * chi0_next;
    for (int j = 0; j < n; ++j) dv0_next += gf[j] * chif_next[j];
    AxisRates rate_next{ag.b0 * dv0_next, std::abs(ag.b0 * dv0_next)};
    for (int j = 0; j < n; ++j) {
      dvf_next[j] = -ag.d * dv0_next - hf[j] * chif_next[j];
      const double term = b[j] * dvf_next[j];
      rate_next.f += term;
      rate_next.scale += std::abs(term);
    }
    if (!std::isfinite(dv0_next) || !std::isfinite(rate_next.f) || !std::isfinite(out.delta)) {
      out.status = AxisStatus::kDiverged;
      break;
    }
    if (out.delta <= s.tolerance) {
      // chi^l -> chi^{l+1} moved by at most varsigma_1: stop, keeping the
      // policy generated by chi^l (step 6: "choose dV^l").
      out.converged = true;
      break;
    }
    chi0 = chi0_next;
    std::swap(chif, chif_next);
    dv0 = dv0_next;
    std::swap(dvf, dvf_next);
    rate = rate_next;
  }
  out.chi0 = chi0;
  out.dv0 = dv0;
  out.rate = rate;
  out.chif = chif;
  out.dvf = dvf;
  return out;
}

// Axis a's policy, costates, rate and HJB residual into res (a diverged
// axis: no policy).
void StoreAxis(const AxisGame& ag, int a, int n, const AxisIteration& it, SngResult& res) {
  res.axis_status[a] = it.status;
  res.iterations = std::max(res.iterations, it.iterations);
  if (it.status == AxisStatus::kDiverged) {
    res.converged = false;
    res.policy.dv_leader_mps[a] = 0.0;
    for (int j = 0; j < n; ++j) res.policy.dv_follower_mps[j][a] = 0.0;
    return;
  }
  res.final_delta_chi = std::max(res.final_delta_chi, it.delta);
  if (!it.converged) res.converged = false;
  res.policy.dv_leader_mps[a] = it.dv0;
  res.chi_leader[a] = it.chi0;
  for (int j = 0; j < n; ++j) {
    res.policy.dv_follower_mps[j][a] = it.dvf[j];
    res.chi_follower[j][a] = it.chif[j];
  }
  res.dw_dt_m2ps[a] = it.rate.f;
  double hjb = std::abs(LeaderUtility(ag, it.dv0, it.dvf) + it.chi0 * it.rate.f);
  for (int j = 0; j < n; ++j) hjb = std::max(hjb, std::abs(FollowerUtility(ag, it.dv0, it.dvf[j]) + it.chif[j] * it.rate.f));
  res.hjb_residual_max[a] = hjb;
}

}  // namespace

SngResult SolveSng(const FormationDeviation& f, const GameWeights& g, const SngSettings& s, const SngWarmStart* warm) {
  CheckSngInput(f, g, s);
  const int n = static_cast<int>(f.b_follower_m.size());
  SngResult res;
  res.policy.dv_follower_mps.assign(n, Eigen::Vector3d::Zero());
  res.chi_follower.assign(n, s.chi0);
  res.chi_leader = s.chi0;
  res.converged = true;
  std::vector<double> work(4 * static_cast<size_t>(n));
  double* chif = work.data();
  AxisGame ag;
  for (int a = 0; a < 3; ++a) {
    MakeAxisGame(f, g, a, ag);
    if (!(ag.w > kAtRestW_m2) || n == 0) {
      res.axis_status[a] = AxisStatus::kAtRest;
      continue;
    }
    double chi0 = s.chi0[a];
    if (WarmUsable(warm, n, s.chi0[a], a)) {
      chi0 = warm->chi_leader[a];
      for (int j = 0; j < n; ++j) chif[j] = warm->chi_follower[j][a];
    } else {
      std::fill(chif, chif + n, s.chi0[a]);
    }
    const AxisIteration it = IterateAxis(ag, s, n, chi0, chif, chif + n, chif + 2 * n, chif + 3 * n);
    StoreAxis(ag, a, n, it, res);
  }
  return res;
}

}  // namespace uavform
