// Run-folder benchmarks: writing and reading trajectory.csv and w.csv
// through run/ (std::to_chars / std::from_chars, streamed through a fixed
// buffer). Run:
//   build/bench/uavform_run_bench --benchmark_min_time=1
// bytes_per_second is the CSV text written or read per second of wall time
// (the writer formats on a thread of its own, so the calling thread's CPU
// time would overstate it). Writing includes the fsync of both CSVs.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "run/run_data.hpp"
#include "run/run_writer.hpp"

namespace uavform::run {
namespace {

namespace fs = std::filesystem;

// A run like the paper's: 7 UAVs at 50 Hz, with full-precision values.
RunData PaperLikeRun(int times) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  RunData run;
  for (int u = 0; u < 7; ++u) run.uavs.push_back({"s" + std::to_string(u + 1), u == 3, u == 3 ? 0 : (u < 3 ? u + 1 : u), {}});
  for (int k = 0; k < times; ++k) {
    for (auto& t : run.uavs) {
      TrackSample s;
      s.t_s = k / 50.0;
      s.position_m = {30.45 * s.t_s + 10 * n(rng), 20 * n(rng), 500 + 5 * n(rng)};
      s.V_mps = 30.45 + n(rng);
      s.gamma_rad = 0.01 * n(rng);
      s.psi_rad = 0.02 * n(rng);
      s.thrust_N = 69.1 + n(rng);
      s.alpha_rad = 0.0914 + 0.001 * n(rng);
      s.sigma_rad = 0.01 * n(rng);
      s.dv_raw_mps = {n(rng), n(rng), n(rng)};
      s.dv_cmd_mps = {n(rng), n(rng), n(rng)};
      t.samples.push_back(s);
    }
    run.w_m2.emplace_back(std::abs(n(rng)), std::abs(n(rng)), std::abs(n(rng)));
    run.pi_iterations.push_back(38);
    run.pi_converged.push_back(1);
    run.pi_delta_chi.push_back(1e-6);
    run.pi_hjb_residual.push_back(1e-9);
  }
  return run;
}

fs::path BenchDir() { return fs::temp_directory_path() / ("uavform_run_bench_" + std::to_string(::getpid())); }

double CsvBytes(const fs::path& d) {
  return static_cast<double>(fs::file_size(d / "trajectory.csv") + fs::file_size(d / "w.csv"));
}

// 60 s of the paper's output rate: 21 007 trajectory rows.
void BM_WriteRunFolder(benchmark::State& state) {
  const RunData run = PaperLikeRun(3001);
  const fs::path d = BenchDir();
  for (auto _ : state) WriteRunFolder(d, run, "{}\n");
  state.SetBytesProcessed(static_cast<int64_t>(CsvBytes(d) * state.iterations()));
  fs::remove_all(d);
}
BENCHMARK(BM_WriteRunFolder)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReadRunFolder(benchmark::State& state) {
  const fs::path d = BenchDir();
  WriteRunFolder(d, PaperLikeRun(3001), "{}\n");
  for (auto _ : state) {
    RunData r = LoadRunFolder(d);
    benchmark::DoNotOptimize(r.uavs.back().samples.back().position_m);
  }
  state.SetBytesProcessed(static_cast<int64_t>(CsvBytes(d) * state.iterations()));
  fs::remove_all(d);
}
BENCHMARK(BM_ReadRunFolder)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace uavform::run

BENCHMARK_MAIN();
