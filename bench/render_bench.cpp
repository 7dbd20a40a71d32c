// Renderer benchmarks on the paper scenario at 1280x720 with 4x MSAA:
//  - BM_RenderFrame/<view>: draw + readback of one frame (the GL part);
//  - BM_EncodePng/<level>: libpng on one such frame, per zlib level;
//  - BM_PaperFramesBothViews: the whole pipeline as `uavform render` runs it
//    (two drawing threads, PNG on two worker threads) for the paper
//    scenario's 40 s at 30 fps, both views, i.e. 2 x 1201 frames; reports
//    frames/s;
//  - BM_PaperFramesThreads/<drawing threads>/<PNG threads>: the same with
//    other thread counts.
// Run: build/bench/uavform_render_bench
#include <benchmark/benchmark.h>

#include <filesystem>

#include "render/frame_renderer.hpp"
#include "render/gl_context.hpp"
#include "render/mesh.hpp"
#include "image/png_io.hpp"
#include "render/render_job.hpp"
#include "run/run_data.hpp"
#include "sim/closed_loop.hpp"
#include "sim/run_output.hpp"
#include "sim/scene_file.hpp"

namespace uavform {
namespace {

namespace fs = std::filesystem;

// Simulates the paper scenario to 40 s once, into a temporary run folder.
const fs::path& PaperRun() {
  static const fs::path dir = [] {
    Scenario s = LoadSceneFile(std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml");
    s.t_end_s = 40.0;
    const fs::path d = fs::temp_directory_path() / "uavform_render_bench_run";
    SimulateToFolder(d, s);
    return d;
  }();
  return dir;
}

void BM_RenderFrame(benchmark::State& state) {
  const render::View view = state.range(0) == 0 ? render::View::kInertial : render::View::kRelative;
  auto ctx = render::CreateGlContext(render::Backend::kOsmesa);
  const run::RunData run = run::LoadRunFolder(PaperRun());
  render::MeshData mesh = render::LoadShippedMesh();
  render::NormalizeMesh(mesh, {}, run.length_m, 0.37);
  render::FrameRenderer r(run, mesh, view, render::RenderOptions{});
  image::RgbImage img;
  double t = 0;
  for (auto _ : state) {
    r.Render(t, img);
    t = t + 1.0 / 30 > 40 ? 0 : t + 1.0 / 30;
  }
  state.counters["draw_ms"] = 1e3 * r.timings().draw_s / r.timings().frames;
  state.counters["readback_ms"] = 1e3 * r.timings().readback_s / r.timings().frames;
  state.SetLabel(render::ToString(view));
}
BENCHMARK(BM_RenderFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_EncodePng(benchmark::State& state) {
  auto ctx = render::CreateGlContext(render::Backend::kOsmesa);
  const run::RunData run = run::LoadRunFolder(PaperRun());
  render::MeshData mesh = render::LoadShippedMesh();
  render::NormalizeMesh(mesh, {}, run.length_m, 0.37);
  render::FrameRenderer r(run, mesh, render::View::kInertial, render::RenderOptions{});
  image::RgbImage img;
  r.Render(20.0, img);
  const fs::path out = fs::temp_directory_path() / "uavform_bench_frame.png";
  const int level = static_cast<int>(state.range(0));
  const auto filter = static_cast<image::PngFilter>(state.range(1));
  for (auto _ : state) image::WritePng(out, img, {level, filter});
  state.counters["bytes"] = static_cast<double>(fs::file_size(out));
  state.SetLabel(filter == image::PngFilter::kNone ? "no filter" : filter == image::PngFilter::kUp ? "filter up" : "adaptive filter");
}
// Args: zlib level, PngFilter (0 none, 1 up, 2 adaptive).
BENCHMARK(BM_EncodePng)->Args({1, 0})->Args({1, 1})->Args({1, 2})->Args({3, 0})->Args({6, 2})->Unit(benchmark::kMillisecond);

void BM_PaperFramesBothViews(benchmark::State& state) {
  render::RenderJob job;
  job.run_dir = PaperRun();
  job.out_dir = fs::temp_directory_path() / "uavform_render_bench_out";
  job.stills = false;
  render::RenderReport rep;
  for (auto _ : state) rep = render::RunRenderJob(job);
  state.counters["frames"] = rep.frames;
  state.counters["frames_per_s"] = rep.frames / rep.wall_s;
  state.counters["draw_s"] = rep.draw_s;
  state.counters["readback_s"] = rep.readback_s;
  state.counters["png_thread_s"] = rep.encode_s;
  fs::remove_all(job.out_dir);
}
BENCHMARK(BM_PaperFramesBothViews)->Unit(benchmark::kSecond)->Iterations(1);

// The same frames with other thread counts: Args are the drawing threads
// (each with its own GL context) and the PNG encoder threads. llvmpipe's own
// rasteriser threads per context are LP_NUM_THREADS (2 unless set).
void BM_PaperFramesThreads(benchmark::State& state) {
  render::RenderJob job;
  job.run_dir = PaperRun();
  job.out_dir = fs::temp_directory_path() / "uavform_render_bench_out";
  job.stills = false;
  job.render_threads = static_cast<int>(state.range(0));
  job.encoder_threads = static_cast<int>(state.range(1));
  render::RenderReport rep;
  for (auto _ : state) rep = render::RunRenderJob(job);
  state.counters["frames_per_s"] = rep.frames / rep.wall_s;
  state.counters["draw_s"] = rep.draw_s;
  state.counters["readback_s"] = rep.readback_s;
  state.counters["png_thread_s"] = rep.encode_s;
  fs::remove_all(job.out_dir);
}
BENCHMARK(BM_PaperFramesThreads)->Args({1, 2})->Args({2, 1})->Args({2, 2})->Args({3, 2})->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace uavform

BENCHMARK_MAIN();
