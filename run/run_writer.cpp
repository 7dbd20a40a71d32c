#include "run/run_writer.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <cstdio>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "io/atomic_write.hpp"
#include "run/number_text.hpp"
#include "run/schema.hpp"

namespace uavform::run {

namespace fs = std::filesystem;

namespace {

// Longest formatted trajectory row: 20 doubles, a slot, an id, a role.
constexpr size_t kMaxRowChars = 20 * (kMaxDoubleChars + 1) + 24 + 64 + 12;

}  // namespace

// Output times waiting to be formatted, then their text waiting to be written.
struct RunFolderWriter::Batch {
  std::vector<double> t_s;
  std::vector<TrackSample> samples;  // t_s.size() x UAVs
  std::vector<WSample> w;
  // The formatted text (not zeroed before use: only [0, *_chars) is read).
  std::unique_ptr<char[]> traj_text, w_text;
  size_t traj_capacity = 0, w_capacity = 0, traj_chars = 0, w_chars = 0;
  bool formatted = false;
  void Clear() {
    t_s.clear();
    samples.clear();
    w.clear();
    traj_chars = w_chars = 0;
    formatted = false;
  }
};

// The formatting threads. `order` holds the submitted batches in submit
// order; `queue` those no thread has taken yet. The thread that finds the
// oldest batch formatted and no other thread writing takes the write turn
// and writes, in order, every formatted batch at the front of `order`.
struct RunFolderWriter::Worker {
  std::mutex mu;
  std::condition_variable cv;
  std::deque<std::unique_ptr<Batch>> order, spare;
  std::deque<Batch*> queue;
  bool closing = false, writing = false;
  std::exception_ptr error;
  std::vector<std::thread> threads;
};

RunFolderWriter::RunFolderWriter(const fs::path& dir, std::vector<UavRole> uavs, std::string who)
    : dir_(dir), uavs_(std::move(uavs)), who_(std::move(who)), current_(new Batch), worker_(new Worker) {
  for (const UavRole& u : uavs_) {
    if (!IsUavId(u.id)) throw std::invalid_argument(who_ + ": UAV id \"" + ValidUtf8(u.id) + "\" is not " + kUavIdRule);
  }
  std::error_code ec;
  for (fs::path d = dir_; !d.empty() && !fs::exists(d, ec); d = d.parent_path()) {
    created_dirs_.push_back(d);
    if (d == d.parent_path()) break;
  }
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error(who_ + ": cannot create output folder " + dir_.string() + ": " + ec.message());
  traj_ = std::make_unique<io::StreamingFile>(dir_ / kTrajectoryFile, who_);
  w_ = std::make_unique<io::StreamingFile>(dir_ / kWFile, who_);
  traj_->Append(HeaderLine(kTrajectoryColumns));
  traj_->Append("\n");
  w_->Append(HeaderLine(kWColumns));
  w_->Append("\n");
  const unsigned threads = std::thread::hardware_concurrency() > 1 ? kFormatThreads : 1;
  for (unsigned i = 0; i < threads; ++i) worker_->threads.emplace_back([this] { Work(); });
}

void RunFolderWriter::Work() {
  Worker& w = *worker_;
  std::unique_lock<std::mutex> lock(w.mu);
  for (;;) {
    w.cv.wait(lock, [&] { return !w.queue.empty() || w.closing; });
    if (w.queue.empty()) return;
    Batch* b = w.queue.front();
    w.queue.pop_front();
    if (!w.error) {
      lock.unlock();
      try {
        Format(*b);
      } catch (...) {
        lock.lock();
        if (!w.error) w.error = std::current_exception();
        lock.unlock();
      }
      lock.lock();
    }
    b->formatted = true;
    if (w.writing) continue;  // the thread with the write turn will write it
    w.writing = true;
    while (!w.order.empty() && w.order.front()->formatted) {
      std::unique_ptr<Batch> done = std::move(w.order.front());
      w.order.pop_front();
      if (!w.error) {
        lock.unlock();
        try {
          traj_->Append(std::string_view(done->traj_text.get(), done->traj_chars));
          w_->Append(std::string_view(done->w_text.get(), done->w_chars));
        } catch (...) {
          lock.lock();
          if (!w.error) w.error = std::current_exception();
          lock.unlock();
        }
        lock.lock();
      }
      done->Clear();
      w.spare.push_back(std::move(done));
      w.cv.notify_all();
    }
    w.writing = false;
  }
}

RunFolderWriter::~RunFolderWriter() {
  // Abandoned (an exception, an interruption): drop what is queued, stop the
  // threads; then remove the temporary files, and the folders this writer
  // created if nothing else was put there meanwhile.
  {
    std::lock_guard<std::mutex> lock(worker_->mu);
    worker_->queue.clear();
    worker_->closing = true;
  }
  worker_->cv.notify_all();
  for (std::thread& t : worker_->threads) {
    if (t.joinable()) t.join();
  }
  traj_.reset();
  w_.reset();
  if (committed_) return;
  for (const fs::path& d : created_dirs_) {
    std::error_code ignored;
    if (!fs::remove(d, ignored)) break;  // not empty (or gone): keep it and its parents
  }
}

void RunFolderWriter::Append(double t_s, std::span<const TrackSample> per_uav, const WSample& ws) {
  if (per_uav.size() != uavs_.size()) {
    throw std::invalid_argument(who_ + ": " + std::to_string(per_uav.size()) + " samples for " +
                                std::to_string(uavs_.size()) + " UAVs");
  }
  current_->t_s.push_back(t_s);
  current_->samples.insert(current_->samples.end(), per_uav.begin(), per_uav.end());
  current_->w.push_back(ws);
  ++rows_;
  if (current_->t_s.size() >= kBatchTimes) Submit();
}

void RunFolderWriter::Submit() {
  Worker& w = *worker_;
  std::unique_ptr<Batch> next;
  {
    std::unique_lock<std::mutex> lock(w.mu);
    // Back-pressure: at most kBatchesInFlight batches are held.
    w.cv.wait(lock, [&] { return w.order.size() < kBatchesInFlight || w.error; });
    if (w.error) std::rethrow_exception(w.error);
    w.queue.push_back(current_.get());
    w.order.push_back(std::move(current_));
    if (!w.spare.empty()) {
      next = std::move(w.spare.front());
      w.spare.pop_front();
    }
  }
  w.cv.notify_all();
  current_ = next ? std::move(next) : std::make_unique<Batch>();
}

void RunFolderWriter::Format(Batch& b) const {
  const size_t n = uavs_.size();
  const auto room = [](std::unique_ptr<char[]>& text, size_t& capacity, size_t need) {
    if (capacity < need) {
      text.reset(new char[need]);
      capacity = need;
    }
    return text.get();
  };
  char* p = room(b.traj_text, b.traj_capacity, b.t_s.size() * n * kMaxRowChars);
  char* q = room(b.w_text, b.w_capacity, b.t_s.size() * 8 * (kMaxDoubleChars + 1));
  for (size_t k = 0; k < b.t_s.size(); ++k) {
    const std::span<const TrackSample> per_uav(b.samples.data() + k * n, n);
    const WSample& ws = b.w[k];
    char t_text[kMaxDoubleChars];
    const size_t t_len = static_cast<size_t>(FormatDouble(t_text, b.t_s[k]) - t_text);
    for (size_t u = 0; u < n; ++u) {
      const TrackSample& s = per_uav[u];
      const UavRole& role = uavs_[u];
      p = std::copy(t_text, t_text + t_len, p);
      *p++ = ',';
      p = std::copy(role.id.begin(), role.id.end(), p);
      const std::string_view r = role.leader ? ",leader," : ",follower,";
      p = std::copy(r.begin(), r.end(), p);
      p = FormatInt(p, role.slot);
      const double values[] = {s.position_m.x(), s.position_m.y(), s.position_m.z(), s.V_mps, s.gamma_rad, s.psi_rad,
                               s.thrust_N, s.alpha_rad, s.sigma_rad, s.dv_raw_mps.x(), s.dv_raw_mps.y(), s.dv_raw_mps.z(),
                               s.dv_cmd_mps.x(), s.dv_cmd_mps.y(), s.dv_cmd_mps.z(), s.wind_mps.x(), s.wind_mps.y(),
                               s.wind_mps.z(), s.safety_change_mps};
      for (double v : values) {
        *p++ = ',';
        p = FormatDouble(p, v);
      }
      *p++ = '\n';
    }
    q = std::copy(t_text, t_text + t_len, q);
    for (int a = 0; a < 3; ++a) {
      *q++ = ',';
      q = FormatDouble(q, ws.w_m2[a]);
    }
    *q++ = ',';
    q = FormatInt(q, ws.pi_iterations);
    *q++ = ',';
    *q++ = ws.pi_converged ? '1' : '0';
    *q++ = ',';
    q = FormatDouble(q, ws.pi_delta_chi);
    *q++ = ',';
    q = FormatDouble(q, ws.pi_hjb_residual);
    *q++ = '\n';
  }
  b.traj_chars = static_cast<size_t>(p - b.traj_text.get());
  b.w_chars = static_cast<size_t>(q - b.w_text.get());
}

void RunFolderWriter::Commit(const std::string& summary_json) {
  if (!current_->t_s.empty()) Submit();
  {
    std::lock_guard<std::mutex> lock(worker_->mu);
    worker_->closing = true;
  }
  worker_->cv.notify_all();
  for (std::thread& t : worker_->threads) t.join();
  if (worker_->error) std::rethrow_exception(worker_->error);
  // Both CSVs complete and synced before anything under a final name changes.
  traj_->Finish();
  w_->Finish();
  io::StreamingFile summary(dir_ / kSummaryFile, who_);
  summary.Append(summary_json);
  summary.Finish();
  // Two runs committing into one folder at once would interleave their
  // renames (one's trajectory.csv with the other's summary.json, a folder
  // that looks complete): the commits take the folder's lock in turn, so
  // the last one leaves its three files.
  const int lock_fd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (lock_fd < 0) throw std::runtime_error(who_ + ": cannot open the folder " + dir_.string() + ": " + std::strerror(errno));
  struct Unlock {
    int fd;
    ~Unlock() { ::close(fd); }  // closing releases the lock
  } unlock{lock_fd};
  while (::flock(lock_fd, LOCK_EX) != 0) {
    if (errno == EINTR) continue;
    // A file system without flock (Lustre mounted without it says ENOSYS,
    // some network file systems ENOLCK or EOPNOTSUPP): commit unlocked, as
    // before, rather than fail a finished run.
    if (errno == ENOSYS || errno == ENOLCK || errno == EOPNOTSUPP || errno == EINVAL) break;
    throw std::runtime_error(who_ + ": cannot lock the folder " + dir_.string() + ": " + std::strerror(errno));
  }
  // From here the folder is incomplete until the new summary.json is in place.
  std::error_code ec;
  fs::remove(dir_ / kSummaryFile, ec);
  if (ec) throw std::runtime_error(who_ + ": cannot remove the old " + (dir_ / kSummaryFile).string() + ": " + ec.message());
  committed_ = true;  // from here a failure leaves the folder, without summary.json
  traj_->Commit();
  w_->Commit();
  summary.Commit();
}

void WriteRunFolder(const fs::path& dir, const RunData& run, const std::string& summary_json) {
  std::vector<UavRole> roles;
  for (const UavTrack& t : run.uavs) roles.push_back({t.id, t.leader, t.slot});
  RunFolderWriter w(dir, roles, "WriteRunFolder()");
  const size_t n = run.uavs.empty() ? 0 : run.uavs.front().samples.size();
  std::vector<TrackSample> row(run.uavs.size());
  for (size_t k = 0; k < n; ++k) {
    for (size_t u = 0; u < run.uavs.size(); ++u) {
      if (run.uavs[u].samples.size() != n) throw std::invalid_argument("WriteRunFolder(): the UAVs' samples differ in number");
      row[u] = run.uavs[u].samples[k];
    }
    WSample ws;
    ws.t_s = row.front().t_s;
    if (k < run.w_m2.size()) ws.w_m2 = run.w_m2[k];
    if (k < run.pi_iterations.size()) ws.pi_iterations = run.pi_iterations[k];
    if (k < run.pi_converged.size()) ws.pi_converged = run.pi_converged[k];
    if (k < run.pi_delta_chi.size()) ws.pi_delta_chi = run.pi_delta_chi[k];
    if (k < run.pi_hjb_residual.size()) ws.pi_hjb_residual = run.pi_hjb_residual[k];
    w.Append(ws.t_s, row, ws);
  }
  w.Commit(summary_json);
}

bool IsUavId(std::string_view id) {
  if (id.empty() || id.size() > 64 || ValidUtf8(id) != id) return false;
  for (char c : id) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f || c == '"' || c == ',') return false;
  }
  return true;
}

std::string ValidUtf8(std::string_view s) {
  std::string o;
  o.reserve(s.size());
  size_t i = 0;
  auto cont = [&](size_t k) { return k < s.size() && (static_cast<unsigned char>(s[k]) & 0xC0) == 0x80; };
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    size_t len = 0;
    if (c < 0x80) len = 1;
    else if (c >= 0xC2 && c <= 0xDF) len = 2;
    else if (c >= 0xE0 && c <= 0xEF) len = 3;
    else if (c >= 0xF0 && c <= 0xF4) len = 4;
    bool ok = len > 0 && i + len <= s.size();
    for (size_t k = 1; ok && k < len; ++k) ok = cont(i + k);
    if (ok && len == 3) {
      const unsigned char c1 = static_cast<unsigned char>(s[i + 1]);
      ok = !(c == 0xE0 && c1 < 0xA0) && !(c == 0xED && c1 >= 0xA0);  // overlong, surrogates
    }
    if (ok && len == 4) {
      const unsigned char c1 = static_cast<unsigned char>(s[i + 1]);
      ok = !(c == 0xF0 && c1 < 0x90) && !(c == 0xF4 && c1 >= 0x90);
    }
    if (ok) {
      o.append(s.substr(i, len));
      i += len;
    } else {
      char b[5];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      o += b;
      ++i;
    }
  }
  return o;
}

}  // namespace uavform::run
