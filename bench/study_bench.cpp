// Study benchmarks: 1000 variants of the paper's scene (60 s simulated each)
// on 1 and 2 threads, and the peak memory of a 10 000-variant study. Each
// runs the whole study once (RunStudy: the thread pool, the shard file, the
// merge into results.csv and study.json) into a temporary folder. And the
// merge alone (MergeStudy) of made-up shards of 10^5 and 10^6 rows. Run:
//   build/bench/uavform_study_bench --benchmark_filter=BM_StudyPaper1000
//   build/bench/uavform_study_bench --benchmark_filter=BM_Study10kPeakMemory
//   build/bench/uavform_study_bench --benchmark_filter=BM_StudyMerge/1000000/
//   build/bench/uavform_study_bench --benchmark_filter=BM_StudyThreadsVsProcesses
// The peak is the process's (getrusage), so run a memory benchmark in a
// process of its own, as above; BM_Study10kPeakMemory fails (SkipWithError)
// above 200 MB.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "study/study_runner.hpp"
#include "study/synthetic_shards.hpp"  // tests/study/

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

// The same variants on N threads of one process and in N single-thread
// shard processes side by side (fork; each RunStudy --shard k/N, --jobs 1),
// back to back in one run. Arg: N. Counters: threads_s, processes_s (until
// the last child exits; the shards are not merged) and threads_over_processes
// (target <= 1.05). 400 jittered paper variants, 60 s simulated each.
void BM_StudyThreadsVsProcesses(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const study::StudySpec spec = Spec(400, "");
  const fs::path dir = fs::temp_directory_path() / ("uavform_jobs_bench_" + std::to_string(::getpid()));
  double threads_s = 0, processes_s = 0;
  for (auto _ : state) {
    fs::remove_all(dir);
    study::StudyRunOptions o;
    o.out_dir = dir / "threads";
    o.jobs = n;
    const auto t0 = std::chrono::steady_clock::now();
    study::RunStudy(spec, o);
    threads_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto t1 = std::chrono::steady_clock::now();
    std::vector<pid_t> children;
    for (int k = 0; k < n; ++k) {
      const pid_t c = fork();
      if (c == 0) {
        study::StudyRunOptions s;
        s.out_dir = dir / "processes";
        s.jobs = 1;
        s.shard_index = k;
        s.shard_count = n;
        int code = 0;
        try {
          study::RunStudy(spec, s);
        } catch (...) {
          code = 1;
        }
        std::_Exit(code);
      }
      children.push_back(c);
    }
    bool failed = false;
    for (pid_t c : children) {
      int status = 0;
      failed = failed || waitpid(c, &status, 0) != c || !WIFEXITED(status) || WEXITSTATUS(status) != 0;
    }
    processes_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    if (failed) state.SkipWithError("a shard process failed");
  }
  fs::remove_all(dir);
  state.counters["threads_s"] = threads_s;
  state.counters["processes_s"] = processes_s;
  state.counters["threads_over_processes"] = processes_s > 0 ? threads_s / processes_s : 0;
}
BENCHMARK(BM_StudyThreadsVsProcesses)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// `study merge` of made-up shards (tests/study/synthetic_shards.hpp) of the
// tiny study of docs/studies.md (Scale): paper_hexagon, simulation.t_end_s
// uniform, keep 0; 4 shards, three written in a two-thread completion
// order. Arg: rows. Counters: rows_per_s (target >= 100 000 at 10^6),
// peak_rss_MB (the process's, taken before the check), shard_MB. Then
// checks results.csv against the shards' lines sorted as text (fails on a
// difference).
void BM_StudyMerge(benchmark::State& state) {
  const long rows = state.range(0);
  const fs::path dir = fs::temp_directory_path() / ("uavform_merge_bench_" + std::to_string(::getpid()));
  const study::StudySpec spec = study::ParseStudy(
      "name = \"tiny\"\nbase = \"paper_hexagon\"\nsamples = " + std::to_string(rows) +
          "\nseed = 1\nkeep = 0\n[random]\n\"simulation.t_end_s\" = { uniform = [0.02, 0.04] }\n",
      "tiny.toml", fs::temp_directory_path());
  fs::remove_all(dir);
  test::WriteSyntheticShards(dir, spec, 4, 2);
  double shard_bytes = 0;
  for (const auto& e : fs::directory_iterator(dir / "shards")) shard_bytes += static_cast<double>(e.file_size());
  double wall_s = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const study::MergeReport rep = study::MergeStudy(dir);
    wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(rep.variants);
  }
  state.counters["rows_per_s"] = static_cast<double>(rows) / wall_s;
  state.counters["peak_rss_MB"] = PeakRssMb();
  state.counters["shard_MB"] = shard_bytes / 1e6;
  std::ifstream in(dir / "results.csv");
  const std::string merged((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (merged != test::ConcatenatedAndSorted(dir, ".csv", study::ResultsHeader(study::VariantMaker(spec).columns()))) {
    state.SkipWithError("results.csv is not the shards' lines sorted by index");
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_StudyMerge)->Arg(100000)->Arg(1000000)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace uavform

BENCHMARK_MAIN();
