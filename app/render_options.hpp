#pragma once
/// @file render_options.hpp
/// The rendering options of `render`, `run` and `snapshot`, defined once:
/// the drawing options all three take (view, size, backend, mesh, camera,
/// msaa, trail, background, mesh scale, stretch) and the frame options of
/// `render` and `run` (fps, frames, shard, video, stills, threads, PNG level).

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "render/render_job.hpp"

namespace uavform::app {

struct RenderArgs {
  std::string view = "both";
  std::string size = "1280x720";
  double fps = 30;
  std::optional<std::string> frames, shard;
  bool video = false;
  bool no_video = false;  ///< run's --no-video (run encodes the videos unless told not to)
  bool video_by_default = false;  ///< run: the videos were not asked for with --video (messages say so)
  bool resume = false;
  std::string backend = "auto";
  std::optional<std::string> mesh;
  std::string mesh_forward = "+x", mesh_up = "+z";
  std::string camera = "auto";
  int msaa = 4;
  double trail_s = 0;
  std::string background = "#ffffff";
  double mesh_scale = 0, stretch = 0;
  bool no_stills = false;
  int threads = 2;
  int zlib_level = 1;
};

/// --view, --size (size_help describes it), --backend, --mesh, --mesh-forward,
/// --mesh-up, --camera, --msaa, --trail, --background, --mesh-scale, --stretch.
void AddDrawOptions(CLI::App* c, RenderArgs& a, const std::string& size_help);

/// The drawing options and --fps, --no-stills, --threads, --png-level; with
/// full (render) also --video, --frames, --shard and --resume, without it
/// (run, which always encodes the videos) --no-video.
void AddRenderOptions(CLI::App* c, RenderArgs& a, bool full);

/// Checks the options and turns them into a job (exit 2 through BadInput for
/// a bad value, naming the option); the caller sets the run and output
/// folders. Everything that does not need the run is checked here, before a
/// scene is simulated: --size, --frames and --shard as whole strings of
/// digits, --video with every frame, an even size and ffmpeg on PATH, the mesh axes, and the
/// --mesh file, which is read (a file assimp cannot read is LoadMesh's
/// run-time error).
render::RenderJob MakeJob(const RenderArgs& a);
/// Starts the job's OpenGL backend once and lets it go: a backend that
/// cannot start (a missing libOSMesa and libEGL) is found before a scene is
/// simulated into the output folder. Throws as CreateGlContext() does.
void ProbeBackend(const render::RenderJob& job);

}  // namespace uavform::app
