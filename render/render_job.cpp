#include "render/render_job.hpp"
#include "io/bad_input.hpp"

#include "io/atomic_write.hpp"
#include "io/interrupt.hpp"
#include "io/subprocess.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "run/run_data.hpp"

namespace uavform::render {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A bounded queue of images and the threads that encode them.
class PngWriterPool {
 public:
  PngWriterPool(int threads, image::PngOptions opt) : opt_(opt) {
    for (int i = 0; i < std::max(1, threads); ++i) workers_.emplace_back([this] { Work(); });
  }
  // Reached without Close() only while an exception unwinds (a failed
  // frame, an interruption): the images not yet started are dropped; those
  // being encoded are finished, so every frame file is whole.
  ~PngWriterPool() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      queue_.clear();
    }
    Close();
  }

  void Submit(fs::path path, image::RgbImage img) {
    std::unique_lock<std::mutex> lock(mu_);
    space_.wait(lock, [&] { return queue_.size() < kMaxQueued || error_; });
    if (error_) std::rethrow_exception(error_);
    queue_.push_back({std::move(path), std::move(img)});
    ready_.notify_one();
  }

  /// Waits for every queued image; rethrows the first encoding error.
  void Close() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      closing_ = true;
    }
    ready_.notify_all();
    for (auto& t : workers_) {
      if (t.joinable()) t.join();
    }
    workers_.clear();
  }
  void ThrowIfFailed() const {
    if (error_) std::rethrow_exception(error_);
  }
  double encode_s() const { return encode_s_; }

 private:
  static constexpr size_t kMaxQueued = 6;
  struct Item {
    fs::path path;
    image::RgbImage img;
  };
  void Work() {
    for (;;) {
      Item item;
      {
        std::unique_lock<std::mutex> lock(mu_);
        ready_.wait(lock, [&] { return !queue_.empty() || closing_; });
        if (queue_.empty()) return;
        item = std::move(queue_.front());
        queue_.pop_front();
        space_.notify_one();
      }
      const auto t0 = Clock::now();
      try {
        image::WritePng(item.path, item.img, opt_);
      } catch (const std::exception&) {
        // Kept whole: a destination that is not a file (std::invalid_argument)
        // is bad input, exit 2, where a full disk is exit 1.
        std::lock_guard<std::mutex> lock(mu_);
        if (!error_) error_ = std::current_exception();
        space_.notify_all();
      }
      std::lock_guard<std::mutex> lock(mu_);
      encode_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
    }
  }
  image::PngOptions opt_;
  std::mutex mu_;
  std::condition_variable ready_, space_;
  std::deque<Item> queue_;
  std::vector<std::thread> workers_;
  bool closing_ = false;
  std::exception_ptr error_;
  double encode_s_ = 0;
};

void MakeWritableDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output folder " + dir.string() + ": " + ec.message());
  if (access(dir.c_str(), W_OK) != 0) throw std::runtime_error("output folder " + dir.string() + " is not writable");
}

}  // namespace

std::string FfmpegPath() {
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= p.size()) {
    const size_t end = p.find(':', start);
    const fs::path cand = fs::path(p.substr(start, end - start)) / "ffmpeg";
    if (access(cand.c_str(), X_OK) == 0) return cand.string();
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

namespace {

std::string FormatFps(double fps) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", fps);
  return b;
}

// ffmpeg reads an argument starting with '-' as an option and one with a
// colon as protocol:rest; the file: protocol takes any path as it is.
std::string FfmpegFile(const fs::path& p) { return "file:" + p.string(); }

// The image2 demuxer expands printf-style patterns in the whole name, so a
// '%' in the folder must be doubled.
std::string FramePattern(const fs::path& frames_dir) {
  std::string dir;
  for (char c : frames_dir.string()) {
    dir += c;
    if (c == '%') dir += '%';
  }
  return dir + "/frame_%06d.png";
}

// Encodes frames 0 .. frames-1 of frames_dir, exactly those.
void EncodeVideo(const fs::path& frames_dir, int frames, double fps, const fs::path& mp4) {
  const std::string ffmpeg = FfmpegPath();
  if (ffmpeg.empty()) {
    throw std::runtime_error("encoding the videos needs ffmpeg, which is not on PATH (Debian package: ffmpeg)");
  }
  const std::string who = "EncodeVideo(" + mp4.string() + ")";
  io::WriteAtomically(mp4, who, [&](const fs::path& tmp) {
    const io::ChildResult r = io::RunProgram(
        {ffmpeg, "-nostdin", "-y", "-loglevel", "error", "-framerate", FormatFps(fps), "-start_number", "0", "-i",
         FfmpegFile(FramePattern(frames_dir)), "-frames:v", std::to_string(frames), "-c:v", "libx264", "-preset",
         "medium", "-crf", "18", "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4", FfmpegFile(tmp)},
        who);
    // ffmpeg 5.1 exits 0 when it cannot write the end of the file ("Error
    // writing trailer of X: No space left on device"), leaving a truncated
    // video: at -loglevel error, anything it says is a failure.
    if (r.status != 0 || !io::OneLine(r.output).empty()) {
      const std::string said = io::OneLine(r.output);
      throw std::runtime_error("ffmpeg failed to encode " + mp4.string() + ": " +
                               (said.empty() ? io::DescribeWaitStatus(r.status) : said));
    }
  });
}

// A frame an earlier run of this render finished (resume): a file that
// decodes completely as a PNG of this render's size. Frames are renamed into
// place whole, so a torn or foreign file here means something else wrote it.
bool FrameIsComplete(const fs::path& png, int width, int height) {
  std::error_code ec;
  if (!fs::is_regular_file(png, ec)) return false;
  try {
    const image::RgbImage img = image::ReadPng(png);
    return img.width == width && img.height == height;
  } catch (const std::exception&) {
    return false;
  }
}

// The frame number of "frame_<digits>.png", or nothing for any other name.
std::optional<long long> FrameNumber(const std::string& name) {
  constexpr std::string_view prefix = "frame_", suffix = ".png";
  if (name.size() <= prefix.size() + suffix.size() || name.rfind(prefix, 0) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return std::nullopt;
  }
  const char* first = name.data() + prefix.size();
  const char* last = name.data() + name.size() - suffix.size();
  if (!std::all_of(first, last, [](char c) { return c >= '0' && c <= '9'; })) return std::nullopt;
  long long k = 0;
  const auto [end, ec] = std::from_chars(first, last, k);
  if (ec == std::errc::result_out_of_range) return std::numeric_limits<long long>::max();
  return end == last ? std::optional<long long>(k) : std::nullopt;
}

// A render owns its frames folder: frames numbered count or more are left
// from an earlier, longer render (or a higher --fps) and would be read as
// this run's, so they go. Frames below count are this run's numbers, written
// by this render or by another shard of it.
void RemoveFramesFrom(const fs::path& frames_dir, int count) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(frames_dir, ec)) {
    const auto k = FrameNumber(e.path().filename().string());
    if (!k || *k < count || !e.is_regular_file()) continue;
    if (!fs::remove(e.path(), ec) && ec) {
      throw std::runtime_error("cannot remove the earlier render's " + e.path().string() + ": " + ec.message());
    }
  }
  if (ec) throw std::runtime_error("cannot list " + frames_dir.string() + ": " + ec.message());
}

}  // namespace

int FrameCount(double t_begin_s, double t_end_s, double fps) {
  return static_cast<int>(std::floor((t_end_s - t_begin_s) * fps + 1e-9)) + 1;
}

namespace {

// The frames [a, b) this render draws, checked against the run's count.
struct FrameRange {
  int a = 0, b = 0;
};
FrameRange CheckJob(const RenderJob& job, int total) {
  if (job.first_frame && job.end_frame && *job.end_frame <= *job.first_frame) {
    throw BadInput("--frames A:B: need A < B, got " + std::to_string(*job.first_frame) + ":" +
                                std::to_string(*job.end_frame));
  }
  if (job.first_frame && (*job.first_frame < 0 || *job.first_frame >= total)) {
    throw BadInput("--frames A:B: A = " + std::to_string(*job.first_frame) + " is not a frame of this run (" +
                                std::to_string(total) + " frames at " + FormatFps(job.fps) + " fps: 0.." +
                                std::to_string(total - 1) + ")");
  }
  const int a = std::clamp(job.first_frame.value_or(0), 0, total);
  const int b = std::clamp(job.end_frame.value_or(total), a, total);
  const bool every_frame = a == 0 && b == total && job.shard_count == 1;
  if (job.video && !every_frame) {
    throw BadInput("--video needs every frame: drop --frames/--shard, or encode the merged frames with ffmpeg");
  }
  return {a, b};
}

// The aircraft for stills (full detail) and for frames: the shipped mesh's
// coarse level of detail unless the aircraft are drawn large (chase camera,
// big frames).
struct Meshes {
  MeshData full, coarse;
  bool coarse_frames = false;
  const MeshData& frames() const { return coarse_frames ? coarse : full; }
};
Meshes LoadMeshes(const RenderJob& job, const RunData& run) {
  Meshes m;
  m.full = job.mesh_path.empty() ? LoadShippedMesh() : LoadMesh(job.mesh_path);
  NormalizeMesh(m.full, job.mesh_axes, run.length_m, run.cg_fraction);
  m.coarse_frames = job.mesh_path.empty() && job.options.camera != CameraPreset::kChase && job.options.width <= 1600;
  if (m.coarse_frames) {
    m.coarse = LoadShippedMesh(true);
    NormalizeMesh(m.coarse, job.mesh_axes, run.length_m, run.cg_fraction);
  }
  return m;
}

// One frame to draw.
struct FrameTask {
  View view;
  int k;
  fs::path png;
};

// Every frame of [a, b) in this shard, view by view, but those --resume
// keeps (counted in report.kept); each view's folder made and cleared of
// frames beyond the run's count.
std::vector<FrameTask> ListFrames(const RenderJob& job, int total, FrameRange range, RenderReport& report) {
  std::vector<FrameTask> tasks;
  for (View view : job.views) {
    const fs::path frames_dir = job.out_dir / "frames" / ToString(view);
    MakeWritableDir(frames_dir);
    RemoveFramesFrom(frames_dir, total);
    for (int k = range.a; k < range.b; ++k) {
      if (k % job.shard_count != job.shard_index) continue;
      io::ThrowIfInterrupted();
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06d.png", k);
      if (job.resume && FrameIsComplete(frames_dir / name, job.options.width, job.options.height)) {
        ++report.kept;
        continue;
      }
      tasks.push_back({view, k, frames_dir / name});
    }
  }
  return tasks;
}

// Drawing threads, each with its own context (the calling thread's is the
// first) and one renderer at a time, take the next task until none is left.
// llvmpipe's draw calls, vertex stage and scene binning run on the thread
// that issues them; a second such thread keeps both cores busy while the
// first waits for its rasteriser. Frames do not depend on which thread drew
// them (renders are bit-identical for any thread count).
class FrameDrawing {
 public:
  FrameDrawing(const RenderJob& job, const RunData& run, const MeshData& mesh, const std::vector<FrameTask>& tasks,
               PngWriterPool& pool, RenderReport& report, const std::function<void(int, int)>& progress)
      : job_(job), run_(run), mesh_(mesh), tasks_(tasks), pool_(pool), report_(report), progress_(progress),
        done_(report.kept), todo_(report.kept + static_cast<int>(tasks.size())) {}

  // Draws every task on `threads` threads; returns the frames written.
  int Run(int threads) {
    threads = std::clamp(threads, 1, std::max(1, todo_));
    std::vector<std::thread> extra;
    for (int t = 1; t < threads; ++t) extra.emplace_back(&FrameDrawing::Draw, this, true);
    Draw(false);  // on this thread's context
    for (auto& t : extra) t.join();
    if (error_) std::rethrow_exception(error_);
    return done_ - report_.kept;
  }

 private:
  void Draw(bool make_context) {
    std::unique_ptr<GlContext> own;
    RenderTimings timings;
    try {
      if (make_context) own = CreateGlContext(report_.backend);
      std::optional<FrameRenderer> renderer;
      View view = View::kInertial;
      auto add_timings = [&] {
        if (!renderer) return;
        timings.draw_s += renderer->timings().draw_s;
        timings.readback_s += renderer->timings().readback_s;
      };
      for (size_t i; !failed_ && (i = next_++) < tasks_.size();) {
        io::ThrowIfInterrupted();
        const FrameTask& task = tasks_[i];
        if (!renderer || view != task.view) {
          add_timings();
          view = task.view;
          renderer.reset();  // one framebuffer at a time
          renderer.emplace(run_, mesh_, view, job_.options);
          std::lock_guard<std::mutex> lock(mu_);
          report_.msaa_samples = renderer->msaa_samples();
        }
        image::RgbImage img;
        renderer->Render(run_.t_begin_s + task.k / job_.fps, img);
        pool_.Submit(task.png, std::move(img));
        std::lock_guard<std::mutex> lock(mu_);
        ++done_;
        if (progress_) progress_(done_, todo_);
      }
      add_timings();
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu_);
      if (!error_) error_ = std::current_exception();
      failed_ = true;
    }
    std::lock_guard<std::mutex> lock(mu_);
    report_.draw_s += timings.draw_s;
    report_.readback_s += timings.readback_s;
  }

  const RenderJob& job_;
  const RunData& run_;
  const MeshData& mesh_;
  const std::vector<FrameTask>& tasks_;
  PngWriterPool& pool_;
  RenderReport& report_;
  const std::function<void(int, int)>& progress_;
  std::atomic<size_t> next_{0};
  std::atomic<bool> failed_{false};
  std::mutex mu_;  // guards done_, the progress callback, report_'s sums and error_
  int done_;       // frames kept or written
  const int todo_;
  std::exception_ptr error_;
};

// The final stills: each view at the end of the run, 1.5 times the frame
// size, with the full mesh and the best PNG compression.
void RenderFinalStills(const RenderJob& job, const RunData& run, const MeshData& mesh, RenderReport& report) {
  for (View view : job.views) {
    io::ThrowIfInterrupted();
    RenderOptions still = job.options;
    still.width = job.options.width * 3 / 2;
    still.height = job.options.height * 3 / 2;
    FrameRenderer sr(run, mesh, view, still);
    image::RgbImage img;
    sr.Render(run.t_end_s, img);
    const fs::path path = job.out_dir / (std::string(ToString(view)) + ".png");
    image::PngOptions best = job.png;
    best.zlib_level = 6;
    best.filter = image::PngFilter::kAdaptive;
    image::WritePng(path, img, best);
    report.stills.push_back(path);
  }
}

}  // namespace

RenderReport RunRenderJob(const RenderJob& job, const std::function<void(int, int)>& progress) {
  if (!(job.fps > 0 && job.fps <= 240)) throw BadInput("fps must be in (0, 240]");
  if (job.shard_count < 1 || job.shard_index < 0 || job.shard_index >= job.shard_count) {
    throw BadInput("--shard K/N needs 0 <= K < N");
  }
  const auto wall0 = Clock::now();
  const RunData run = LoadRunFolder(job.run_dir);
  const int total = FrameCount(run.t_begin_s, run.t_end_s, job.fps);
  const FrameRange range = CheckJob(job, total);
  // The backend first: a missing one is found before anything is written.
  auto ctx = CreateGlContext(job.backend);
  const Meshes meshes = LoadMeshes(job, run);
  MakeWritableDir(job.out_dir);
  RenderReport report;
  report.gl_description = ctx->Describe();
  report.backend = ctx->backend();
  const std::vector<FrameTask> tasks = ListFrames(job, total, range, report);
  if (progress && report.kept > 0) progress(report.kept, report.kept + static_cast<int>(tasks.size()));
  PngWriterPool pool(job.encoder_threads, job.png);
  report.frames = FrameDrawing(job, run, meshes.frames(), tasks, pool, report, progress).Run(job.render_threads);
  if (job.stills) RenderFinalStills(job, run, meshes.full, report);
  pool.Close();
  pool.ThrowIfFailed();
  report.encode_s = pool.encode_s();
  if (job.video) {
    for (View view : job.views) {
      io::ThrowIfInterrupted();
      const fs::path mp4 = job.out_dir / (std::string(ToString(view)) + ".mp4");
      EncodeVideo(job.out_dir / "frames" / ToString(view), total, job.fps, mp4);
      report.videos.push_back(mp4);
    }
  }
  report.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  return report;
}

RenderReport RenderStillsAt(const RenderJob& job, const RunData& run, const std::vector<StillRequest>& stills) {
  const auto wall0 = Clock::now();
  MeshData mesh = job.mesh_path.empty() ? LoadShippedMesh() : LoadMesh(job.mesh_path);
  NormalizeMesh(mesh, job.mesh_axes, run.length_m, run.cg_fraction);
  auto ctx = CreateGlContext(job.backend);  // a missing backend stops here, before a folder is made
  for (const StillRequest& s : stills) MakeWritableDir(s.path.parent_path().empty() ? "." : s.path.parent_path());
  RenderReport report;
  report.gl_description = ctx->Describe();
  report.backend = ctx->backend();
  PngWriterPool pool(job.encoder_threads, job.png);
  // One renderer per view, in the order the views first appear.
  std::vector<View> views;
  for (const StillRequest& s : stills) {
    if (std::find(views.begin(), views.end(), s.view) == views.end()) views.push_back(s.view);
  }
  for (View view : views) {
    FrameRenderer renderer(run, mesh, view, job.options);
    report.msaa_samples = renderer.msaa_samples();
    for (const StillRequest& s : stills) {
      if (s.view != view) continue;
      io::ThrowIfInterrupted();  // SIGINT or SIGTERM: stop before the next still
      image::RgbImage img;
      renderer.Render(s.t_s, img);
      pool.Submit(s.path, std::move(img));
      report.stills.push_back(s.path);
      ++report.frames;
    }
    report.draw_s += renderer.timings().draw_s;
    report.readback_s += renderer.timings().readback_s;
  }
  pool.Close();
  pool.ThrowIfFailed();
  report.encode_s = pool.encode_s();
  report.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  return report;
}

}  // namespace uavform::render
