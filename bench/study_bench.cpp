// Study benchmarks: 1000 variants of the paper's scene (60 s simulated each)
// on 1 and 2 threads, and the peak memory of a 10 000-variant study. Each
// runs the whole study once (RunStudy: the thread pool, the shard file, the
// merge into results.csv and study.json) into a temporary folder. Run:
//   build/bench/uavform_study_bench --benchmark_filter=BM_StudyPaper1000
//   build/bench/uavform_study_bench --benchmark_filter=BM_Study10kPeakMemory
// The peak is the process's (getrusage), so run the memory benchmark in a
// process of its own, as above; it fails (SkipWithError) above 200 MB.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "study/study_runner.hpp"

namespace uavform {
namespace {

namespace fs = std::filesystem;

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

study::StudySpec Spec(long samples, const std::string& extra) {
  const std::string text = "name = \"bench\"\nbase = \"paper_hexagon\"\nsamples = " + std::to_string(samples) +
                           "\nseed = 1\nkeep = 0\n" + extra +
                           "[random]\n\"uav.position_m\" = { jitter_normal_m = [10.0, 10.0, 5.0] }\n";
  return study::ParseStudy(text, "bench.toml", fs::temp_directory_path());
}

void RunOnce(benchmark::State& state, const study::StudySpec& spec, int jobs) {
  const fs::path dir = fs::temp_directory_path() / ("uavform_study_bench_" + std::to_string(::getpid()));
  study::StudyRunReport rep;
  for (auto _ : state) {
    fs::remove_all(dir);
    study::StudyRunOptions o;
    o.out_dir = dir;
    o.jobs = jobs;
    rep = study::RunStudy(spec, o);
    benchmark::DoNotOptimize(rep.ran);
  }
  fs::remove_all(dir);
  state.counters["variants"] = static_cast<double>(rep.ran);
  state.counters["variants_per_s"] = rep.wall_s > 0 ? rep.ran / rep.wall_s : 0;
  state.counters["simulate_thread_s"] = rep.simulate_s;
  state.counters["make_thread_s"] = rep.make_s;
  state.counters["write_thread_s"] = rep.write_s;
  state.counters["peak_rss_MB"] = PeakRssMb();
}

// The paper's robustness study as shipped (studies/paper_robustness.toml):
// every start jittered, 1000 draws, 60 s simulated each. Arg: threads.
// Targets: <= 40 s with 2 threads; 2 threads >= 1.8x the variants/s of 1.
void BM_StudyPaper1000(benchmark::State& state) {
  RunOnce(state, Spec(1000, ""), static_cast<int>(state.range(0)));
}
BENCHMARK(BM_StudyPaper1000)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// 10 000 variants, 10 s simulated each (the memory does not grow with the
// simulated time: no trajectory is kept), 2 threads. Target: peak <= 200 MB.
void BM_Study10kPeakMemory(benchmark::State& state) {
  RunOnce(state, Spec(10000, "[grid]\n\"simulation.t_end_s\" = [10.0]\n"), 2);
  if (PeakRssMb() > 200.0) state.SkipWithError("peak resident memory above 200 MB");
}
BENCHMARK(BM_Study10kPeakMemory)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace uavform

BENCHMARK_MAIN();
