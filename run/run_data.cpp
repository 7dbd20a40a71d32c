#include "run/run_data.hpp"
#include "io/bad_input.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>
#include <unordered_map>

#include "io/read_file.hpp"
#include "run/line_reader.hpp"
#include "run/number_text.hpp"
#include "run/run_summary.hpp"
#include "run/run_writer.hpp"
#include "run/schema.hpp"

namespace uavform::run {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const fs::path& f, size_t line, std::string_view key, const std::string& why) {
  throw RunFolderError(f.string() + ":" + std::to_string(line) + ": " + std::string(key) + ": " + why);
}

std::string Shown(std::string_view s) {
  std::string o = "\"";
  // Bytes that are not UTF-8 are shown as \xHH, so the message is text.
  for (char c : ValidUtf8(s.substr(0, 40))) o += (static_cast<unsigned char>(c) < 0x20) ? '?' : c;
  if (s.size() > 40) o += "...";
  return o + "\"";
}

// The columns of a header line, by name.
struct Header {
  std::vector<std::string> names;
  int Find(std::string_view name) const {
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

Header ReadHeader(LineReader& in, const fs::path& f) {
  std::string_view line;
  if (!in.Next(line)) Fail(f, 1, "header", "the file is empty");
  if (line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // a UTF-8 byte-order mark (spreadsheets write one)
  Header h;
  size_t start = 0;
  for (;;) {
    const size_t c = line.find(',', start);
    const std::string_view name = line.substr(start, c == std::string_view::npos ? std::string_view::npos : c - start);
    if (name.empty()) Fail(f, 1, "header", "column " + std::to_string(h.names.size() + 1) + " has no name");
    if (h.Find(name) >= 0) Fail(f, 1, name, "the column appears twice");
    h.names.emplace_back(name);
    if (c == std::string_view::npos) break;
    start = c + 1;
  }
  return h;
}

// Column positions of a schema's columns in a file (-1: absent).
template <size_t N>
std::array<int, N> Locate(const Header& h, const std::array<std::string_view, N>& columns, int required, const fs::path& f) {
  std::array<int, N> at{};
  for (size_t i = 0; i < N; ++i) {
    at[i] = h.Find(columns[i]);
    if (at[i] < 0 && static_cast<int>(i) < required) Fail(f, 1, columns[i], "missing column");
  }
  return at;
}

// The optional columns first .. last: all present or all absent.
template <size_t N>
bool AllOrNone(const std::array<int, N>& at, int first, int last, const std::array<std::string_view, N>& columns,
               const fs::path& f) {
  int present = 0;
  for (int i = first; i <= last; ++i) present += at[i] >= 0;
  if (present == 0) return false;
  if (present != last - first + 1) {
    for (int i = first; i <= last; ++i) {
      if (at[i] < 0) {
        Fail(f, 1, columns[i], "missing column (the columns " + std::string(columns[first]) + " to " +
                                   std::string(columns[last]) + " come all together or not at all)");
      }
    }
  }
  return true;
}

// One row's fields, checked as they are read.
class Row {
 public:
  Row(const fs::path& f, size_t line, const std::string_view* fields) : f_(f), line_(line), fields_(fields) {}
  std::string_view Text(int col) const { return fields_[col]; }
  double Number(int col, std::string_view name, double lo, double hi) const {
    const std::string_view s = fields_[col];
    const std::optional<double> v = ParseDouble(s);
    if (!v) Fail(f_, line_, name, Shown(s) + " is not a number");
    if (!std::isfinite(*v)) Fail(f_, line_, name, "the value " + std::string(s) + " is not finite");
    if (*v < lo || *v > hi) Fail(f_, line_, name, FormatNumber(*v) + " is outside [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]");
    return *v;
  }
  long long Integer(int col, std::string_view name, long long lo, long long hi) const {
    const std::string_view s = fields_[col];
    const std::optional<long long> v = ParseInt(s);
    if (!v) Fail(f_, line_, name, Shown(s) + " is not an integer");
    if (*v < lo || *v > hi) Fail(f_, line_, name, std::string(s) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return *v;
  }

 private:
  const fs::path& f_;
  size_t line_;
  const std::string_view* fields_;
};

// Splits a data line and checks its field count.
size_t Fields(std::string_view line, std::vector<std::string_view>& out, size_t ncols, const fs::path& f, size_t lineno,
              bool unterminated) {
  const size_t n = SplitFields(line, out.data(), out.size());
  if (n != ncols) {
    Fail(f, lineno, "row", "expected " + std::to_string(ncols) + " fields, got " + std::to_string(n) +
                                (unterminated ? " (truncated file?)" : ""));
  }
  return n;
}

// A text field written with CSV quotes by another program ("s1").
std::string_view Unquoted(std::string_view s) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"' && s.substr(1, s.size() - 2).find('"') == std::string_view::npos) {
    return s.substr(1, s.size() - 2);
  }
  return s;
}

double Lerp(double a, double b, double u) { return a + (b - a) * u; }

// summary.json (run_summary.hpp), and what the rest of the reader takes from it.
void ReadSummary(const fs::path& path, RunData& run) {
  std::vector<UavRole> roles;
  for (const UavTrack& t : run.uavs) roles.push_back({t.id, t.leader, t.slot});
  std::string text;
  try {
    text = io::ReadWholeFile(path);  // "PATH: cannot read: REASON", a run-folder error here
  } catch (const std::exception& e) {
    throw RunFolderError(e.what());
  }
  const RunSummary s = ParseSummary(text, path, roles);
  run.scene = s.scene.value_or(run.scene);
  if (s.slots_m) run.slots_m = *s.slots_m;
  run.relative_origin_m = s.relative_origin_m.value_or(run.relative_origin_m);
  run.relative_velocity_mps = s.relative_velocity_mps.value_or(run.relative_velocity_mps);
  run.length_m = s.length_m.value_or(run.length_m);
  run.semi_span_m = s.semi_span_m.value_or(run.semi_span_m);
  run.cg_fraction = s.cg_fraction.value_or(run.cg_fraction);
  run.conflict_distance_m = s.safety.min_distance_m.value_or(run.conflict_distance_m);
  run.converged_w_m2 = s.converged_w_m2.value_or(run.converged_w_m2);
  if (s.t_converged_s && *s.t_converged_s) run.t_converged_s = **s.t_converged_s;
  run.summary = s;
}

void ReadW(const fs::path& path, RunData& run) {
  LineReader in(path);
  const Header h = ReadHeader(in, path);
  const auto at = Locate(h, kWColumns, kWRequiredColumns, path);
  run.has_pi = AllOrNone(at, kWPiIterations, kWColumnCount - 1, kWColumns, path);
  const size_t ncols = h.names.size();
  std::vector<std::string_view> raw(ncols);
  std::string_view line;
  std::array<std::string_view, kWColumnCount> f{};
  while (in.Next(line)) {
    if (line.empty()) continue;
    const size_t lineno = in.line_number();
    Fields(line, raw, ncols, path, lineno, in.last_line_unterminated());
    for (int c = 0; c < kWColumnCount; ++c) {
      if (at[c] >= 0) f[c] = raw[at[c]];
    }
    const Row row(path, lineno, f.data());
    const double t = row.Number(kWT, kWColumns[kWT], -kMaxAbsTime_s, kMaxAbsTime_s);
    if (!run.w_t_s.empty() && t <= run.w_t_s.back()) {
      Fail(path, lineno, "t_s", "time " + FormatNumber(t) + " does not increase (the row before is at " + FormatNumber(run.w_t_s.back()) + ")");
    }
    run.w_t_s.push_back(t);
    Eigen::Vector3d w;
    for (int a = 0; a < 3; ++a) w[a] = row.Number(kWX + a, kWColumns[kWX + a], 0, kMaxW_m2);
    run.w_m2.push_back(w);
    if (run.has_pi) {
      run.pi_iterations.push_back(static_cast<int>(row.Integer(kWPiIterations, kWColumns[kWPiIterations], 0, 1000000000)));
      run.pi_converged.push_back(static_cast<char>(row.Integer(kWPiConverged, kWColumns[kWPiConverged], 0, 1)));
      run.pi_delta_chi.push_back(row.Number(kWPiDeltaChi, kWColumns[kWPiDeltaChi], 0, std::numeric_limits<double>::max()));
      run.pi_hjb_residual.push_back(
          row.Number(kWPiHjbResidual, kWColumns[kWPiHjbResidual], 0, std::numeric_limits<double>::max()));
    }
  }
}

}  // namespace

std::vector<bool> RunData::leader_flags() const {
  std::vector<bool> l;
  for (const UavTrack& t : uavs) l.push_back(t.leader);
  return l;
}

int RunData::leader_index() const {
  for (size_t i = 0; i < uavs.size(); ++i) {
    if (uavs[i].leader) return static_cast<int>(i);
  }
  return 0;
}

namespace {

// One row of trajectory.csv: the sample and whose it is.
struct TrackRow {
  TrackSample s;
  std::string_view id;
  bool leader = false;
  int slot = 0;
};

// Reads trajectory.csv row by row. Rows come in blocks of one time; the first
// block defines the UAVs, and every later block needs the same UAVs, roles
// and slots, one row each.
class TrajectoryReader {
 public:
  explicit TrajectoryReader(const fs::path& csv) : csv_(csv), in_(csv) {
    const Header h = ReadHeader(in_, csv);
    at_ = Locate(h, kTrajectoryColumns, kTrajectoryRequiredColumns, csv);
    run_.has_dv = AllOrNone(at_, kTrajDvxRaw, kTrajDvzCmd, kTrajectoryColumns, csv);
    run_.has_wind = AllOrNone(at_, kTrajWindX, kTrajWindZ, kTrajectoryColumns, csv);
    run_.has_safety = at_[kTrajSafetyChange] >= 0;
    ncols_ = h.names.size();
    raw_.resize(ncols_);
  }

  RunData Read() {
    std::string_view line;
    while (in_.Next(line)) {
      lineno_ = in_.line_number();
      if (line.empty()) continue;
      Fields(line, raw_, ncols_, csv_, lineno_, in_.last_line_unterminated());
      std::array<std::string_view, kTrajectoryColumnCount> f{};
      for (int c = 0; c < kTrajectoryColumnCount; ++c) {
        if (at_[c] >= 0) f[c] = raw_[at_[c]];
      }
      const TrackRow r = ParseRow(Row(csv_, lineno_, f.data()));
      if (run_.uavs.empty() || r.s.t_s != block_t_) StartBlock(r.s.t_s);
      const int u = first_block_ ? AddUav(r) : UavOf(r);
      ++in_block_;
      if (first_block_) first_block_bytes_ += line.size() + 1;
      run_.uavs[u].samples.push_back(r.s);
    }
    if (run_.uavs.empty()) Fail(csv_, lineno_, "row", "the file has a header but no samples");
    CloseBlock();
    Finish();
    return std::move(run_);
  }

 private:
  TrackRow ParseRow(const Row& row) const {
    TrackRow r;
    TrackSample& s = r.s;
    s.t_s = row.Number(kTrajT, "t_s", -kMaxAbsTime_s, kMaxAbsTime_s);
    r.id = Unquoted(row.Text(kTrajUav));
    if (!IsUavId(r.id)) Fail(csv_, lineno_, "uav", Shown(r.id) + " is not a UAV id (" + kUavIdRule + ")");
    const std::string_view role = Unquoted(row.Text(kTrajRole));
    if (role != "leader" && role != "follower") Fail(csv_, lineno_, "role", "expected leader or follower, got " + Shown(role));
    r.leader = role == "leader";
    r.slot = static_cast<int>(row.Integer(kTrajSlot, "slot", 0, 1000000));
    if (r.leader != (r.slot == 0)) {
      Fail(csv_, lineno_, "slot", r.leader ? "the leader's slot is 0, got " + std::to_string(r.slot)
                                           : "a follower's slot is 1 or more, got 0");
    }
    for (int a = 0; a < 3; ++a) {
      s.position_m[a] = row.Number(kTrajX + a, kTrajectoryColumns[kTrajX + a], -kMaxAbsPosition_m, kMaxAbsPosition_m);
    }
    s.V_mps = row.Number(kTrajV, "V_mps", 0, kMaxSpeed_mps);
    s.gamma_rad = row.Number(kTrajGamma, "gamma_rad", -kMaxAbsAngle_rad, kMaxAbsAngle_rad);
    s.psi_rad = row.Number(kTrajPsi, "psi_rad", -kMaxAbsHeading_rad, kMaxAbsHeading_rad);
    s.thrust_N = row.Number(kTrajThrust, "thrust_N", -kMaxAbsThrust_N, kMaxAbsThrust_N);
    s.alpha_rad = row.Number(kTrajAlpha, "alpha_rad", -kMaxAbsAngle_rad, kMaxAbsAngle_rad);
    s.sigma_rad = row.Number(kTrajSigma, "sigma_rad", -kMaxAbsAngle_rad, kMaxAbsAngle_rad);
    if (run_.has_dv) {
      for (int a = 0; a < 3; ++a) {
        s.dv_raw_mps[a] = row.Number(kTrajDvxRaw + a, kTrajectoryColumns[kTrajDvxRaw + a], -kMaxAbsCommand_mps, kMaxAbsCommand_mps);
        s.dv_cmd_mps[a] = row.Number(kTrajDvxCmd + a, kTrajectoryColumns[kTrajDvxCmd + a], -kMaxAbsCommand_mps, kMaxAbsCommand_mps);
      }
    }
    if (run_.has_wind) {
      for (int a = 0; a < 3; ++a) s.wind_mps[a] = row.Number(kTrajWindX + a, kTrajectoryColumns[kTrajWindX + a], -kMaxSpeed_mps, kMaxSpeed_mps);
    }
    if (run_.has_safety) s.safety_change_mps = row.Number(kTrajSafetyChange, "safety_change_mps", 0, kMaxAbsCommand_mps);
    return r;
  }

  // A row at a new time: the block before must be complete.
  void StartBlock(double t_s) {
    if (!run_.uavs.empty() && t_s < block_t_) {
      Fail(csv_, lineno_, "t_s", "time goes backwards: " + FormatNumber(t_s) + " s after " + FormatNumber(block_t_) + " s");
    }
    if (!run_.uavs.empty() && first_block_) EndFirstBlock();
    CloseBlock();
    block_t_ = t_s;
    block_line_ = lineno_;
    in_block_ = 0;
    std::fill(seen_.begin(), seen_.end(), 0);
  }

  // Room for every time at once, estimated from the first block's length:
  // no copying of samples as they grow. At most kMaxReservedBytes up front:
  // blank lines or a sparse tail count in the file's size but hold no
  // samples (beyond it, the vectors grow).
  void EndFirstBlock() {
    first_block_ = false;
    seen_.assign(run_.uavs.size(), 0);
    in_block_ = static_cast<int>(run_.uavs.size());
    std::error_code ec;
    const auto bytes = fs::file_size(csv_, ec);
    if (!ec && first_block_bytes_ > 0) {
      constexpr size_t kMaxReservedBytes = size_t{64} << 20;
      const size_t cap = kMaxReservedBytes / (run_.uavs.size() * sizeof(TrackSample));
      const size_t times = std::min<size_t>(static_cast<size_t>(bytes / first_block_bytes_) + 2, cap);
      for (UavTrack& t : run_.uavs) t.samples.reserve(times);
    }
  }

  void CloseBlock() const {
    if (first_block_ || in_block_ == static_cast<int>(run_.uavs.size())) return;
    for (size_t u = 0; u < run_.uavs.size(); ++u) {
      if (!seen_[u]) {
        Fail(csv_, lineno_, "uav", "UAV " + run_.uavs[u].id + " has no row at t = " + FormatNumber(block_t_) +
                                       " s (rows from line " + std::to_string(block_line_) +
                                       "; every time needs one row for every UAV)");
      }
    }
  }

  // A UAV of the first block.
  int AddUav(const TrackRow& r) {
    const std::string key(r.id);
    if (index_of_.count(key)) {
      Fail(csv_, lineno_, "uav", "UAV " + key + " has two rows at t = " + FormatNumber(r.s.t_s) + " s (lines " +
                                     std::to_string(block_line_ + index_of_[key]) + " and " + std::to_string(lineno_) + ")");
    }
    const int u = static_cast<int>(run_.uavs.size());
    index_of_.emplace(key, u);
    run_.uavs.push_back({key, r.leader, r.slot, {}});
    return u;
  }

  // A row of a later block: a UAV of the first, once, in its role and slot.
  int UavOf(const TrackRow& r) {
    int u;
    // Writers keep the order of the first block: try that first.
    if (in_block_ < static_cast<int>(run_.uavs.size()) && run_.uavs[in_block_].id == r.id) {
      u = in_block_;
    } else {
      const auto it = index_of_.find(std::string(r.id));
      if (it == index_of_.end()) {
        Fail(csv_, lineno_, "uav", "UAV " + std::string(r.id) + " has no row at the first time t = " +
                                       FormatNumber(run_.uavs.front().samples.front().t_s) +
                                       " s (every time needs the same UAVs)");
      }
      u = it->second;
    }
    if (seen_[u]) Fail(csv_, lineno_, "uav", "UAV " + std::string(r.id) + " has two rows at t = " + FormatNumber(r.s.t_s) + " s");
    seen_[u] = 1;
    const UavTrack& t = run_.uavs[u];
    if (t.leader != r.leader || t.slot != r.slot) {
      Fail(csv_, lineno_, r.leader != t.leader ? "role" : "slot",
           "UAV " + t.id + " was " + (t.leader ? "the leader" : "a follower in slot " + std::to_string(t.slot)) +
               " in the rows before");
    }
    return u;
  }

  // One leader; the times; without summary.json the relative frame moves
  // with the leader's initial velocity.
  void Finish() {
    int leaders = 0;
    for (const auto& t : run_.uavs) leaders += t.leader;
    if (leaders != 1) {
      Fail(csv_, 2, "role", leaders == 0 ? "no UAV is the leader (exactly one row per time must have role leader)"
                                         : std::to_string(leaders) + " UAVs are leaders; a formation has one");
    }
    run_.t_begin_s = run_.uavs.front().samples.front().t_s;
    run_.t_end_s = run_.uavs.front().samples.back().t_s;
    const TrackSample& l0 = run_.uavs[run_.leader_index()].samples.front();
    run_.relative_velocity_mps = l0.V_mps * Eigen::Vector3d(std::cos(l0.gamma_rad) * std::cos(l0.psi_rad),
                                                            std::cos(l0.gamma_rad) * std::sin(l0.psi_rad), 0.0);
    run_.scene = csv_.parent_path().filename().string();
  }

  const fs::path csv_;
  LineReader in_;
  std::array<int, kTrajectoryColumnCount> at_{};
  size_t ncols_ = 0;
  std::vector<std::string_view> raw_;
  RunData run_;
  std::unordered_map<std::string, int> index_of_;
  std::vector<char> seen_;  // per UAV, in the current block
  int in_block_ = 0;        // rows in the current block
  bool first_block_ = true;
  double block_t_ = 0;
  size_t block_line_ = 0;
  size_t lineno_ = 1;
  size_t first_block_bytes_ = 0;  // the first time's rows, newlines included
};

}  // namespace

RunData LoadTrajectoryCsv(const fs::path& csv) { return TrajectoryReader(csv).Read(); }

RunData LoadRunFolder(const fs::path& dir) {
  RunData run = LoadTrajectoryCsv(dir / kTrajectoryFile);
  std::error_code ec;
  if (fs::exists(dir / kSummaryFile, ec)) ReadSummary(dir / kSummaryFile, run);
  if (fs::exists(dir / kWFile, ec)) ReadW(dir / kWFile, run);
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
  const double dpsi = std::remainder(b.psi_rad - a.psi_rad, 2 * M_PI);
  r.psi_rad = a.psi_rad + u * dpsi;
  r.thrust_N = Lerp(a.thrust_N, b.thrust_N, u);
  r.alpha_rad = Lerp(a.alpha_rad, b.alpha_rad, u);
  r.sigma_rad = Lerp(a.sigma_rad, b.sigma_rad, u);
  r.dv_raw_mps = a.dv_raw_mps + u * (b.dv_raw_mps - a.dv_raw_mps);
  r.dv_cmd_mps = a.dv_cmd_mps + u * (b.dv_cmd_mps - a.dv_cmd_mps);
  r.wind_mps = a.wind_mps + u * (b.wind_mps - a.wind_mps);
  r.safety_change_mps = a.safety_change_mps + u * (b.safety_change_mps - a.safety_change_mps);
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

}  // namespace uavform::run
