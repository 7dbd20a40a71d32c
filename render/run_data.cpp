#include "render/run_data.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace uavform::render {
namespace {

[[noreturn]] void Fail(const std::filesystem::path& f, size_t line, const std::string& why) {
  throw std::runtime_error(f.string() + ":" + std::to_string(line) + ": " + why);
}

std::vector<std::string_view> Split(std::string_view s) {
  std::vector<std::string_view> out;
  size_t start = 0;
  for (;;) {
    const size_t c = s.find(',', start);
    out.push_back(s.substr(start, c == std::string_view::npos ? std::string_view::npos : c - start));
    if (c == std::string_view::npos) break;
    start = c + 1;
  }
  return out;
}

double Number(std::string_view s, const std::filesystem::path& f, size_t line, const std::string& col) {
  double v = 0;
  const auto* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, v);
  if (r.ec != std::errc() || r.ptr != end) Fail(f, line, "column " + col + ": \"" + std::string(s) + "\" is not a number");
  if (!std::isfinite(v)) Fail(f, line, "column " + col + ": value is not finite");
  return v;
}

struct Columns {
  std::map<std::string, size_t> index;
  size_t Need(const std::string& name, const std::filesystem::path& f) const {
    auto it = index.find(name);
    if (it == index.end()) Fail(f, 1, "missing column \"" + name + "\"");
    return it->second;
  }
};

Columns ReadHeader(std::istream& in, const std::filesystem::path& f) {
  std::string header;
  if (!std::getline(in, header)) Fail(f, 1, "empty file");
  if (!header.empty() && header.back() == '\r') header.pop_back();
  Columns c;
  const auto names = Split(header);
  for (size_t i = 0; i < names.size(); ++i) c.index[std::string(names[i])] = i;
  return c;
}

double Lerp(double a, double b, double u) { return a + (b - a) * u; }

}  // namespace

int RunData::leader_index() const {
  for (size_t i = 0; i < uavs.size(); ++i) {
    if (uavs[i].leader) return static_cast<int>(i);
  }
  return 0;
}

RunData LoadTrajectoryCsv(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  if (!in) throw std::runtime_error(csv.string() + ": cannot read trajectory");
  const Columns c = ReadHeader(in, csv);
  const char* numeric[] = {"t_s", "x_m", "y_m", "z_m", "V_mps", "gamma_rad", "psi_rad", "thrust_N", "alpha_rad", "sigma_rad"};
  std::vector<size_t> col;
  for (const char* n : numeric) col.push_back(c.Need(n, csv));
  const size_t uav_col = c.Need("uav", csv), role_col = c.Need("role", csv), slot_col = c.Need("slot", csv);
  const char* dv_names[] = {"dvx_raw_mps", "dvy_raw_mps", "dvz_raw_mps", "dvx_cmd_mps", "dvy_cmd_mps", "dvz_cmd_mps"};
  std::vector<size_t> dv_col;
  for (const char* n : dv_names) {
    if (c.index.count(n)) dv_col.push_back(c.index.at(n));
  }
  const bool has_dv = dv_col.size() == 6;
  const size_t ncols = c.index.size();
  RunData run;
  std::map<std::string, size_t> by_id;
  std::string line;
  size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto f = Split(line);
    if (f.size() != ncols) {
      Fail(csv, lineno, "expected " + std::to_string(ncols) + " fields, got " + std::to_string(f.size()) +
                            (in.eof() ? " (truncated file?)" : ""));
    }
    TrackSample s;
    double v[10];
    for (size_t k = 0; k < col.size(); ++k) v[k] = Number(f[col[k]], csv, lineno, numeric[k]);
    s.t_s = v[0];
    s.position_m = {v[1], v[2], v[3]};
    s.V_mps = v[4];
    s.gamma_rad = v[5];
    s.psi_rad = v[6];
    s.thrust_N = v[7];
    s.alpha_rad = v[8];
    s.sigma_rad = v[9];
    if (has_dv) {
      for (int a = 0; a < 3; ++a) {
        s.dv_raw_mps[a] = Number(f[dv_col[a]], csv, lineno, dv_names[a]);
        s.dv_cmd_mps[a] = Number(f[dv_col[3 + a]], csv, lineno, dv_names[3 + a]);
      }
    }
    const std::string id(f[uav_col]);
    auto it = by_id.find(id);
    if (it == by_id.end()) {
      UavTrack t;
      t.id = id;
      t.leader = f[role_col] == "leader";
      t.slot = static_cast<int>(Number(f[slot_col], csv, lineno, "slot"));
      it = by_id.emplace(id, run.uavs.size()).first;
      run.uavs.push_back(std::move(t));
    }
    UavTrack& t = run.uavs[it->second];
    if (!t.samples.empty() && s.t_s < t.samples.back().t_s) Fail(csv, lineno, "time goes backwards for UAV " + id);
    t.samples.push_back(s);
  }
  if (run.uavs.empty()) Fail(csv, lineno, "no samples");
  run.has_dv = has_dv;
  run.t_begin_s = 1e300;
  run.t_end_s = -1e300;
  for (const auto& t : run.uavs) {
    run.t_begin_s = std::min(run.t_begin_s, t.samples.front().t_s);
    run.t_end_s = std::max(run.t_end_s, t.samples.back().t_s);
  }
  // Without summary.json: the relative frame moves with the leader's initial velocity.
  const TrackSample& l0 = run.uavs[run.leader_index()].samples.front();
  run.relative_velocity_mps = l0.V_mps * Eigen::Vector3d(std::cos(l0.gamma_rad) * std::cos(l0.psi_rad),
                                                         std::cos(l0.gamma_rad) * std::sin(l0.psi_rad), 0.0);
  run.scene = csv.parent_path().filename().string();
  return run;
}

RunData LoadRunFolder(const std::filesystem::path& dir) {
  RunData run = LoadTrajectoryCsv(dir / "trajectory.csv");
  const auto summary = dir / "summary.json";
  if (std::filesystem::exists(summary)) {
    std::ifstream in(summary);
    std::stringstream text;
    text << in.rdbuf();
    run.summary_json = text.str();
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(run.summary_json);
      run.scene = j.value("scene", run.scene);
      if (j.contains("slots_m")) {
        for (const auto& d : j["slots_m"]) run.slots_m.emplace_back(d[0].get<double>(), d[1].get<double>(), d[2].get<double>());
      }
      if (j.contains("relative_frame")) {
        const auto& o = j["relative_frame"]["origin_m"];
        const auto& v = j["relative_frame"]["velocity_mps"];
        run.relative_origin_m = {o[0].get<double>(), o[1].get<double>(), o[2].get<double>()};
        run.relative_velocity_mps = {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
      }
      if (j.contains("airframe")) {
        run.length_m = j["airframe"].value("length_m", run.length_m);
        run.semi_span_m = j["airframe"].value("semi_span_m", run.semi_span_m);
      }
      run.converged_w_m2 = j.value("converged_w_m2", run.converged_w_m2);
      if (j.contains("t_converged_s") && !j["t_converged_s"].is_null()) run.t_converged_s = j["t_converged_s"].get<double>();
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(summary.string() + ": " + e.what());
    }
  }
  const auto wpath = dir / "w.csv";
  if (std::filesystem::exists(wpath)) {
    std::ifstream in(wpath);
    const Columns c = ReadHeader(in, wpath);
    const size_t ct = c.Need("t_s", wpath), cx = c.Need("wx_m2", wpath), cy = c.Need("wy_m2", wpath), cz = c.Need("wz_m2", wpath);
    std::string line;
    size_t lineno = 1;
    while (std::getline(in, line)) {
      ++lineno;
      if (line.empty()) continue;
      const auto f = Split(line);
      if (f.size() != c.index.size()) Fail(wpath, lineno, "expected " + std::to_string(c.index.size()) + " fields");
      run.w_t_s.push_back(Number(f[ct], wpath, lineno, "t_s"));
      run.w_m2.emplace_back(Number(f[cx], wpath, lineno, "wx_m2"), Number(f[cy], wpath, lineno, "wy_m2"),
                            Number(f[cz], wpath, lineno, "wz_m2"));
      if (c.index.count("pi_iterations")) {
        run.pi_iterations.push_back(static_cast<int>(Number(f[c.index.at("pi_iterations")], wpath, lineno, "pi_iterations")));
      }
    }
  }
  return run;
}

Eigen::Vector3d RelativePosition(const RunData& run, const Eigen::Vector3d& p, double t) {
  return p - (run.relative_origin_m + t * run.relative_velocity_mps);
}

TrackSample SampleAt(const UavTrack& track, double t) {
  const auto& s = track.samples;
  if (t <= s.front().t_s) return s.front();
  if (t >= s.back().t_s) return s.back();
  const auto it = std::upper_bound(s.begin(), s.end(), t, [](double v, const TrackSample& x) { return v < x.t_s; });
  const TrackSample& b = *it;
  const TrackSample& a = *(it - 1);
  const double u = b.t_s > a.t_s ? (t - a.t_s) / (b.t_s - a.t_s) : 0.0;
  TrackSample r;
  r.t_s = t;
  r.position_m = a.position_m + u * (b.position_m - a.position_m);
  r.V_mps = Lerp(a.V_mps, b.V_mps, u);
  r.gamma_rad = Lerp(a.gamma_rad, b.gamma_rad, u);
  double dpsi = std::remainder(b.psi_rad - a.psi_rad, 2 * M_PI);
  r.psi_rad = a.psi_rad + u * dpsi;
  r.thrust_N = Lerp(a.thrust_N, b.thrust_N, u);
  r.alpha_rad = Lerp(a.alpha_rad, b.alpha_rad, u);
  r.sigma_rad = Lerp(a.sigma_rad, b.sigma_rad, u);
  return r;
}

Eigen::Vector3d WAt(const RunData& run, double t) {
  if (run.w_t_s.empty()) return Eigen::Vector3d::Zero();
  if (t <= run.w_t_s.front()) return run.w_m2.front();
  if (t >= run.w_t_s.back()) return run.w_m2.back();
  const size_t k = std::upper_bound(run.w_t_s.begin(), run.w_t_s.end(), t) - run.w_t_s.begin();
  const double u = (t - run.w_t_s[k - 1]) / (run.w_t_s[k] - run.w_t_s[k - 1]);
  return run.w_m2[k - 1] + u * (run.w_m2[k] - run.w_m2[k - 1]);
}

}  // namespace uavform::render
