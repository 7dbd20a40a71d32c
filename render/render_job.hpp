#pragma once
/// @file render_job.hpp
/// Renders a run folder into PNG frame sequences, stills and (optionally)
/// H.264 videos:
///   OUT/frames/<view>/frame_NNNNNN.png   frame k shows t = t_begin + k / fps
///   OUT/<view>.png                       the final state, 1.5x the frame size
///   OUT/<view>.mp4                       with video = true (ffmpeg, libx264)
/// PNG encoding runs on worker threads so that it overlaps with drawing;
/// every file is written under a temporary name and renamed into place.
/// A render owns OUT/frames/<view>/: frames numbered at or past the run's
/// frame count are removed first (an earlier, longer render's), so shards of
/// one render still share a folder and a video holds this run's frames only.
/// ffmpeg runs from an argument vector, never a shell.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "image/png_io.hpp"
#include "render/frame_renderer.hpp"
#include "render/gl_context.hpp"
#include "render/mesh.hpp"

namespace uavform::render {

struct RenderJob {
  std::filesystem::path run_dir;   ///< holds trajectory.csv (summary.json, w.csv optional)
  std::filesystem::path out_dir;   ///< frames/, stills and videos go here
  std::vector<View> views{View::kInertial, View::kRelative};
  RenderOptions options;
  double fps = 30;
  std::optional<int> first_frame, end_frame;  ///< --frames A:B, half-open
  int shard_index = 0, shard_count = 1;       ///< --shard K/N: frames with k % N == K
  bool stills = true;
  bool video = false;
  /// Keep every frame already in OUT/frames/<view>/ that decodes as a PNG of
  /// the frame size (from an earlier, interrupted run of the same render)
  /// and render only the others.
  bool resume = false;
  Backend backend = Backend::kAuto;
  std::filesystem::path mesh_path;            ///< empty: the shipped mesh
  MeshAxes mesh_axes;
  int render_threads = 1;                     ///< threads drawing frames, each with its own GL context (2 crashes inside Mesa 22.3, see docs/rendering.md)
  int encoder_threads = 2;                    ///< PNG encoder threads
  image::PngOptions png;
};

struct RenderReport {
  int frames = 0;              ///< frames written (all views)
  int kept = 0;                ///< frames kept from an earlier run (resume), not rendered again
  double wall_s = 0;
  double draw_s = 0, readback_s = 0, encode_s = 0;  ///< encode: summed over worker threads
  std::string gl_description;
  int msaa_samples = 0;        ///< samples per pixel the driver allocated for the frames
  Backend backend = Backend::kAuto;  ///< the backend used (kOsmesa or kEgl once a context was made)
  std::vector<std::filesystem::path> stills, videos;
};

/// Throws std::runtime_error with a clear reason: unreadable run folder,
/// unwritable output folder, bad mesh, missing ffmpeg, a failed encode.
RenderReport RunRenderJob(const RenderJob& job, const std::function<void(int done, int total)>& progress = {});

/// Number of frames at fps for a run from t_begin to t_end.
int FrameCount(double t_begin_s, double t_end_s, double fps);

/// The ffmpeg that encodes the videos: the first on PATH (/usr/bin:/bin when
/// PATH is unset); empty when there is none.
std::string FfmpegPath();

/// One image of a set of stills: the state at t_s in view, written to path.
struct StillRequest {
  View view = View::kInertial;
  double t_s = 0;
  std::filesystem::path path;
};

/// Renders each request of a run already loaded, at job.options' size (not
/// 1.5x) with the full mesh, on job.backend; PNGs (job.png) are encoded on
/// job.encoder_threads threads while drawing. Uses only those fields and
/// job.mesh_path, job.mesh_axes. Creates the folders of the paths; the same
/// t_s in the same view gives the same pixels whatever else is requested.
/// Throws as RunRenderJob.
RenderReport RenderStillsAt(const RenderJob& job, const RunData& run, const std::vector<StillRequest>& stills);

}  // namespace uavform::render
